#!/usr/bin/env python3
"""Run-up of the GearboxNVH FMU in fmpy: 1000 -> 6000 rpm in 2 s through the input `op_speed`.

Writes, into --out-dir (default out/runup):
  runup.csv        time, op_speed, ac_p, ac_spl_fast, hsg_panel_u
  runup_level.png  receiver level against speed: the run-up (short-window RMS of ac_p) over the
                   frequency-domain order sweep at 1x GMF (`gearbox-nvh sweep`); away from the
                   resonances, where transient effects are small, the two agree
  runup.wav        the receiver pressure as sound, normalised to 90 % of full scale, so you can
                   listen to the gear whine sweeping up (1x GMF from 383 Hz to 2300 Hz)

Usage (from the repository root, after `cargo build --release` and `ci/setup-python.sh`):
  target/release/gearbox-nvh package
  .venv/bin/python examples/fmpy_runup.py [--fmu target/fmu/GearboxNVH.fmu] [--duration 2.0]
"""
import argparse
import csv
import pathlib
import subprocess
import sys
import tempfile
import wave

import numpy as np
from fmpy import simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parent.parent
P_REF = 20e-6


def order_sweep(exe, rpm_from, rpm_to):
    """Frequency-domain receiver level at 1x GMF from the CLI's order sweep."""
    with tempfile.TemporaryDirectory() as d:
        out = pathlib.Path(d) / "sweep.csv"
        subprocess.run([str(exe), "sweep", "--from", str(rpm_from), "--to", str(rpm_to), "--out", str(out)],
                       check=True, stdout=subprocess.DEVNULL)
        data = np.genfromtxt(out, delimiter=",", names=True)
    order = np.argsort(data["rpm"])
    return data["rpm"][order], data["spl_db"][order]


def windowed_level(t, p, rpm, window):
    """Receiver level (RMS over `window` seconds) and the speed at each window's centre."""
    n = max(int(round(window / (t[1] - t[0]))), 1)
    m = len(p) // n
    p = p[: m * n].reshape(m, n)
    rms = np.sqrt(np.mean(p**2, axis=1))
    with np.errstate(divide="ignore"):
        level = 20 * np.log10(np.maximum(rms, 1e-30) / P_REF)
    return rpm[: m * n].reshape(m, n).mean(axis=1), level


def write_wav(path, p, rate):
    peak = float(np.max(np.abs(p))) if len(p) else 0.0
    scaled = np.zeros_like(p) if peak == 0 else 0.9 * p / peak
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes((scaled * 32767).astype("<i2").tobytes())
    return peak


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=str(ROOT / "target/fmu/GearboxNVH.fmu"))
    ap.add_argument("--exe", default=str(ROOT / "target/release/gearbox-nvh"), help="gearbox-nvh for the order sweep")
    ap.add_argument("--rpm-from", type=float, default=1000.0)
    ap.add_argument("--rpm-to", type=float, default=6000.0)
    ap.add_argument("--duration", type=float, default=2.0, help="run-up time, s")
    ap.add_argument("--rate", type=int, default=48000, help="output and WAV sample rate, Hz")
    ap.add_argument("--window", type=float, default=0.02, help="RMS window of the level, s")
    ap.add_argument("--out-dir", default=str(ROOT / "out/runup"))
    a = ap.parse_args(argv)

    out = pathlib.Path(a.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    h = 1.0 / a.rate
    ramp = np.array([(0.0, a.rpm_from), (a.duration, a.rpm_to)], dtype=[("time", float), ("op_speed", float)])
    names = ["op_speed", "ac_p", "ac_spl_fast", "hsg_panel_u"]
    r = simulate_fmu(a.fmu, stop_time=a.duration, output_interval=h, input=ramp, output=names)

    with open(out / "runup.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + names)
        for row in r:
            w.writerow([repr(float(x)) for x in row])

    peak = write_wav(out / "runup.wav", np.asarray(r["ac_p"], dtype=float), a.rate)
    rpm_t, level_t = windowed_level(np.asarray(r["time"]), np.asarray(r["ac_p"]), np.asarray(r["op_speed"]), a.window)
    rpm_f, level_f = order_sweep(a.exe, a.rpm_from, a.rpm_to)

    # agreement away from the resonances: compare where the sweep's level changes slowly
    interp = np.interp(rpm_t, rpm_f, level_f)
    slope = np.abs(np.gradient(interp, rpm_t)) if len(rpm_t) > 2 else np.zeros_like(rpm_t)
    calm = (slope < 0.01) & np.isfinite(level_t) & (rpm_t > rpm_t[0] + 200)
    if np.any(calm):
        dev = level_t[calm] - interp[calm]
        print(f"run-up vs order sweep away from resonances: median {np.median(dev):+.2f} dB, max |dev| {np.max(np.abs(dev)):.2f} dB")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(8, 4.5))
        ax.plot(rpm_f, level_f, "k-", lw=1.5, label="order sweep, 1x GMF (frequency domain)")
        ax.plot(rpm_t, level_t, "r.", ms=3, label=f"FMU run-up in fmpy ({a.duration:g} s, {a.window * 1e3:g} ms RMS)")
        ax.set_xlabel("pinion speed [rpm]")
        ax.set_ylabel("receiver level [dB re 20 uPa]")
        finite = level_t[np.isfinite(level_t) & (level_t > 0)]
        low = min(np.min(level_f), np.min(finite) if len(finite) else np.min(level_f)) - 5
        ax.set_ylim(low, np.max(level_f) + 5)
        ax.grid(True, alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / "runup_level.png", dpi=120)
    except ImportError:
        print("matplotlib not installed: no plot", file=sys.stderr)

    print(f"wrote {out / 'runup.csv'}, {out / 'runup.wav'} (peak {peak:.3g} Pa), {out / 'runup_level.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
