"""Issue 5 item 5 (third bullet) and item 6: the LTCA descriptor packaged into an FMU runs in
fmpy, and streaming the same TE and mesh stiffness through `gr_te_ext`/`gr_km_ext` (source
`gr_excitation_source = 2`) reproduces the FMU's internal table (the packaged descriptor, source
-1 = table) within the error that the input interpolation order explains.

The stream (GNVH_LTCA_STREAM_CSV, written by tests/python_masters.rs with the library's
descriptor evaluation) holds e(t) (TE of the table plus the tooth-indexed errors and runout),
k_m(t) and their exact time derivatives along the rigid kinematics at 300 rpm, 5 kN, every
6.25 us. Zero-order hold: fmpy's simulate_fmu sets each input at the communication point t_c and
the FMU holds it over the step (input error u(t) - u(t_c), first order in h). First-order
extrapolation: a loop over fmpy's FMU2Slave also passes du/dt(t_c) through
fmi2SetRealInputDerivatives (input error ~ h^2 u''/2, second order where u is smooth). The
descriptor's stiffness jumps (a tooth pair entering or leaving contact, within one 3 deg knot)
limit both orders near the jumps; the bound used is therefore the instantaneous mesh-force
error of the interpolated inputs computed from the stream itself, not a formula in max|u'|.
"""
import os
import pathlib

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

SPEED, LOAD = 300.0, 5000.0
T_END = 0.02
WINDOW = 0.008  # compare after the start transients of the two runs have decayed


def _file(var):
    v = os.environ.get(var)
    if not v:
        pytest.skip(f"{var} not set: run through `cargo test --release --test python_masters`")
    assert pathlib.Path(v).is_file(), v
    return v


@pytest.fixture(scope="module")
def ltca_fmu():
    return _file("GNVH_LTCA_FMU")


@pytest.fixture(scope="module")
def stream():
    return np.genfromtxt(_file("GNVH_LTCA_STREAM_CSV"), delimiter=",", names=True)


def _c_mesh():
    import json
    d = json.load(open(_file("GNVH_SAMPLE_DESCRIPTOR")))
    c = d["mesh_damping"]
    return c["value"] * (1e3 if c["unit"] == "N s/mm" else 1.0)


def _start(**extra):
    # the same explicit mesh damping in both modes (the table mode would otherwise take the
    # descriptor's, the streamed mode beta * k_bar)
    v = {"op_speed": SPEED, "op_mesh_load": LOAD, "gr_c_mesh": _c_mesh()}
    v.update(extra)
    return v


def _internal(fmu, h):
    return simulate_fmu(fmu, stop_time=T_END, step_size=h, output_interval=h,
                        start_values=_start(), output=["gr_mesh_force", "gr_dte"])


def _streamed(fmu, stream, h, derivatives):
    """fmpy's simulate_fmu with the stream as its input signal (ZOH), or, with `derivatives`,
    a loop over fmpy's FMU2Slave that also passes the exact first time derivatives through
    fmi2SetRealInputDerivatives (fmpy 0.3.32's own set_input_derivatives=True fails for two
    signals: 'Can only assign sequence of same size')."""
    stride = int(round(h / 6.25e-6))
    s = stream[::stride]
    if not derivatives:
        sig = np.array(list(zip(s["time"], s["gr_te_ext"], s["gr_km_ext"])),
                       dtype=[("time", float), ("gr_te_ext", float), ("gr_km_ext", float)])
        return simulate_fmu(fmu, stop_time=T_END, step_size=h, output_interval=h,
                            start_values=_start(gr_excitation_source=2), input=sig,
                            output=["gr_mesh_force", "gr_dte"])
    from fmpy import extract, instantiate_fmu
    from fmpy.simulation import apply_start_values
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    f = instantiate_fmu(extract(fmu), md, fmi_type="CoSimulation")
    apply_start_values(f, md, _start(gr_excitation_source=2))
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    ins = [vr["gr_te_ext"], vr["gr_km_ext"]]
    outs = [vr["gr_mesh_force"], vr["gr_dte"]]
    f.setReal(ins, [s["gr_te_ext"][0], s["gr_km_ext"][0]])
    f.exitInitializationMode()
    n_steps = int(round(T_END / h))
    rows = [(0.0, *f.getReal(outs))]
    for n in range(n_steps):
        f.setReal(ins, [s["gr_te_ext"][n], s["gr_km_ext"][n]])
        f.setRealInputDerivatives(ins, [1, 1], [s["d_te"][n], s["d_km"][n]])
        f.doStep(n * h, (n + 1) * h - n * h)
        rows.append(((n + 1) * h, *f.getReal(outs)))
    f.terminate()
    f.freeInstance()
    return np.array(rows, dtype=[("time", float), ("gr_mesh_force", float), ("gr_dte", float)])


def _error(a, b):
    m = a["time"] >= WINDOW
    assert np.allclose(a["time"], b["time"])
    ptp = np.ptp(a["gr_mesh_force"][m])
    return float(np.max(np.abs(a["gr_mesh_force"][m] - b["gr_mesh_force"][m])) / ptp)


def test_packaged_sample_descriptor_validates_and_runs_in_fmpy(ltca_fmu):
    assert validate_fmu(ltca_fmu) == []
    md = read_model_description(ltca_fmu)
    names = {v.name: v for v in md.modelVariables}
    assert names["gr_excitation_file"].type == "String"
    assert names["gr_excitation_source"].start == "-1"
    r = simulate_fmu(ltca_fmu, stop_time=0.02, output_interval=1e-4,
                     start_values={"op_speed": SPEED, "op_mesh_load": LOAD},
                     output=["gr_mesh_force", "hsg_panel_u"])
    assert len(r) == 201 and np.all(np.isfinite(r["gr_mesh_force"]))
    # the default is the packaged table: it differs from the model file's Fourier series
    f = simulate_fmu(ltca_fmu, stop_time=0.02, output_interval=1e-4,
                     start_values={"op_speed": SPEED, "op_mesh_load": LOAD,
                                   "gr_excitation_source": 0},
                     output=["gr_mesh_force"])
    assert np.max(np.abs(r["gr_mesh_force"] - f["gr_mesh_force"])) > 0.01 * np.ptp(f["gr_mesh_force"])


def test_fmutool_check_of_the_packaged_descriptor_fmu_reports_nothing(ltca_fmu, fmutool_check):
    fmutool_check(ltca_fmu)


def _input_error_bound(stream, h, derivatives, force):
    """The mesh-force error the input interpolation alone explains, relative to the force's
    peak-to-peak: over every step, max of |k - k_hat| |x| + k |e - e_hat|, with (e, k) the stream
    on its 6.25 us grid, (e_hat, k_hat) what the FMU sees (held, or extrapolated linearly with
    the derivatives) and x = F / k the relative mesh displacement of the internal run."""
    stride = int(round(h / 6.25e-6))
    t, e, k = stream["time"], stream["gr_te_ext"], stream["gr_km_ext"]
    de, dk = stream["d_te"], stream["d_km"]
    n = (len(t) - 1) // stride
    i0 = np.repeat(np.arange(n) * stride, stride)  # start of the step of each fine sample
    j = np.arange(n * stride)
    dt = t[j] - t[i0]
    e_hat = e[i0] + (de[i0] * dt if derivatives else 0.0)
    k_hat = k[i0] + (dk[i0] * dt if derivatives else 0.0)
    x = np.interp(t[j], force["time"], force["gr_mesh_force"]) / k[j]
    m = t[j] >= WINDOW
    b = np.abs(k[j] - k_hat) * np.abs(x) + k[j] * np.abs(e[j] - e_hat)
    ptp = np.ptp(force["gr_mesh_force"][force["time"] >= WINDOW])
    return float(np.max(b[m]) / ptp)


def test_streamed_te_matches_the_internal_table_within_the_interpolation_error(ltca_fmu, stream):
    """Zero-order hold (fmpy's simulate_fmu input) and first-order extrapolation (input
    derivatives) against the internal table, h = 20 and 10 us at 300 rpm (mesh period 8.7 ms,
    the descriptor's 3 deg knots are 72 us apart). The error bound is the instantaneous
    mesh-force error of the interpolated inputs (`_input_error_bound`); the response error stays
    within 4 times it (observed: 0.36 to 2.6 times; the dynamic response amplifies the input
    error at most by that factor in this window). Both errors fall with h, the one with
    derivatives faster (second order away from the stiffness jumps of contact entry and exit)."""
    errs, bounds = {}, {}
    for h in (2.5e-5, 1.25e-5):
        ref = _internal(ltca_fmu, h)
        for d in (False, True):
            errs[(h, d)] = _error(ref, _streamed(ltca_fmu, stream, h, d))
            bounds[(h, d)] = _input_error_bound(stream, h, d, ref)
    print("relative max mesh-force error", errs, "input-interpolation bound", bounds)
    for key, err in errs.items():
        assert err <= 4.0 * bounds[key], (key, err, bounds[key])
    for h in (2.5e-5, 1.25e-5):
        assert errs[(h, True)] < errs[(h, False)]
    # first order with derivatives: halving h divides the error by more than 2 (3.2 here);
    # zero-order hold converges slowly at the stiffness jumps (1.4 here)
    assert errs[(1.25e-5, True)] < 0.5 * errs[(2.5e-5, True)]
    assert errs[(1.25e-5, False)] < errs[(2.5e-5, False)]


def test_example_fmpy_ltca_spectrum_runs(tmp_path):
    """Smoke test of examples/fmpy_ltca_spectrum.py (short run)."""
    import importlib.util
    cli, lib = os.environ.get("GNVH_CLI"), os.environ.get("GNVH_LIBRARY")
    if not cli or not lib:
        pytest.skip("GNVH_CLI/GNVH_LIBRARY not set: run through tests/python_masters.rs")
    path = pathlib.Path(__file__).resolve().parents[2] / "examples" / "fmpy_ltca_spectrum.py"
    spec = importlib.util.spec_from_file_location("fmpy_ltca_spectrum", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "spectrum.png"
    assert mod.main(["--t-end", "0.12", "--out", str(out), "--cli", cli, "--library", lib]) == 0
    assert out.stat().st_size > 10000
