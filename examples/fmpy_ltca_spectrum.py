#!/usr/bin/env python3
"""Package the synthetic 23/67 LTCA-style descriptor into an FMU and plot the order spectrum,
with its sidebands, of an fmpy run (issue 5 item 6).

    cargo build --release
    .venv/bin/python examples/fmpy_ltca_spectrum.py [--rpm 3000] [--t-end 0.6] [--out ltca_spectrum.png]

Steps: `gearbox-nvh package --excitation examples/data/spur_23x67_synthetic.json` (the descriptor
ships in resources/ and is the FMU's default source, `gr_excitation_source = -1`), fmpy runs the
FMU at constant speed, and the spectrum of the mesh force and of the panel acceleration after
the start transient is plotted against the pinion order `f / f_pinion`. The gear-mesh orders are
23, 46, ...; the tooth-indexed errors and runout of the descriptor put sidebands at
`23 h +- k` (pinion shaft) and `23 h +- k 23/67` (gear shaft). The same run with the Fourier
source (`gr_excitation_source = 0`) is drawn for contrast. The per-tooth errors of the gear
repeat once per gear turn, so lines appear at every multiple of the gear order 23/67 around the
mesh orders (the hunting-tooth comb, `analysis::sidebands`); the run should cover several gear
turns (`--t-end` >= 0.3 s at 3000 rpm) to resolve them.
"""
import argparse
import os
import pathlib
import subprocess
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
SAMPLE = ROOT / "examples" / "data" / "spur_23x67_synthetic.json"
Z_P, Z_G = 23, 67


def package(out, cli=None, library=None):
    cli = cli or os.environ.get("GNVH_CLI") or str(ROOT / "target" / "release" / "gearbox-nvh")
    cmd = [cli, "package", "--excitation", str(SAMPLE), "--no-licenses", "-o", str(out)]
    if library:
        cmd += ["--library", str(library)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return out


def run(fmu, rpm, t_end, dt, source):
    from fmpy import simulate_fmu
    return simulate_fmu(fmu, stop_time=t_end, step_size=dt, output_interval=dt,
                        start_values={"op_speed": rpm, "op_mesh_load": 5000.0,
                                      "gr_excitation_source": source},
                        output=["gr_mesh_force", "hsg_panel_a"])


def order_spectrum(r, name, rpm, t_skip):
    m = r["time"] >= t_skip
    y = r[name][m] - np.mean(r[name][m])
    dt = r["time"][1] - r["time"][0]
    w = np.hanning(len(y))
    amp = 2.0 * np.abs(np.fft.rfft(y * w)) / np.sum(w)
    f = np.fft.rfftfreq(len(y), dt)
    return f / (rpm / 60.0), amp


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rpm", type=float, default=3000.0)
    ap.add_argument("--t-end", type=float, default=0.6)
    ap.add_argument("--dt", type=float, default=2e-5)
    ap.add_argument("--out", default="ltca_spectrum.png")
    ap.add_argument("--cli", help="gearbox-nvh executable (default: $GNVH_CLI or target/release)")
    ap.add_argument("--library", help="libgearbox_nvh_fmu.so to ship (default: the packager's)")
    a = ap.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with tempfile.TemporaryDirectory() as tmp:
        fmu = package(pathlib.Path(tmp) / "GearboxNVH_ltca.fmu", a.cli, a.library)
        table = run(str(fmu), a.rpm, a.t_end, a.dt, -1)
        fourier = run(str(fmu), a.rpm, a.t_end, a.dt, 0)
    t_skip = min(0.1, a.t_end / 3)
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    lines = {}
    for ax, name, unit in zip(axes, ["gr_mesh_force", "hsg_panel_a"], ["N", "m/s^2"]):
        o, amp = order_spectrum(table, name, a.rpm, t_skip)
        of, ampf = order_spectrum(fourier, name, a.rpm, t_skip)
        ax.semilogy(of, ampf, color="0.6", lw=0.8, label="Fourier series (source 0)")
        ax.semilogy(o, amp, lw=0.9, label="packaged descriptor (source -1 = table)")
        for h in (1, 2):
            ax.axvline(Z_P * h, color="k", ls=":", lw=0.6)
            for k in (1, 2, 3):
                for s in (-1, 1):
                    ax.axvline(Z_P * h + s * k, color="tab:red", ls="--", lw=0.4, alpha=0.6)
                    ax.axvline(Z_P * h + s * k * Z_P / Z_G, color="tab:green", ls="--", lw=0.4,
                               alpha=0.6)
        ax.set_ylim(amp.max() * 1e-7, amp.max() * 3)
        ax.set_ylabel(f"{name} amplitude ({unit})")
        ax.legend(loc="upper right", fontsize=8)
        lines[name] = (o, amp)
    axes[-1].set_xlim(0, 3 * Z_P)
    axes[-1].set_xlabel("order (f / f_pinion); dotted: mesh orders, red: +-k pinion, green: +-k gear sidebands")
    fig.suptitle(f"Synthetic 23/67 descriptor in the FMU, fmpy at {a.rpm:g} rpm, 5 kN")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    o, amp = lines["gr_mesh_force"]
    at = lambda order: float(amp[np.argmin(np.abs(o - order))])
    print(f"{a.out}: mesh force at order 23: {at(Z_P):.4g} N; sidebands 22/24: "
          f"{at(Z_P - 1):.4g}/{at(Z_P + 1):.4g} N; 23 -+ 23/67: {at(Z_P - Z_P / Z_G):.4g}/"
          f"{at(Z_P + Z_P / Z_G):.4g} N")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
