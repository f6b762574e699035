"""fmpy as a master: validation, simulation with inputs, agreement with the library."""
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu


def test_fmpy_validate_reports_nothing(fmu):
    problems = validate_fmu(fmu)
    assert problems == [], problems


def test_model_description_names_and_structure(fmu):
    md = read_model_description(fmu, validate=True)
    assert md.fmiVersion == "2.0"
    assert md.coSimulation.modelIdentifier == "GearboxNVH"
    assert md.coSimulation.canNotUseMemoryManagementFunctions
    names = {v.name: v for v in md.modelVariables}
    for n in ["op_speed", "op_mesh_load", "gr_te_ext", "gr_km_ext"]:
        assert names[n].causality == "input"
    for n in ["gr_backlash", "gr_k_mean", "gr_force_amp", "gr_te_amp[1]", "gr_te_phase[1]",
              "gr_km_rel[1]", "gr_km_phase[1]", "hsg_alpha", "hsg_beta"]:
        assert names[n].causality == "parameter"
    for n in ["hsg_panel_u", "hsg_panel_v", "hsg_panel_a", "gr_dte", "gr_mesh_force", "gr_contact",
              "gr_contact_events", "ac_p", "ac_spl_fast", "sol_energy_residual"]:
        assert names[n].causality == "output"
    assert names["gr_contact"].type == "Integer"
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert [u.variable for u in md.outputs] == outputs
    assert [u.variable for u in md.initialUnknowns] == outputs
    assert all(v.description for v in md.modelVariables)


def test_simulate_with_a_speed_ramp_input(fmu):
    inputs = np.array([(0.0, 1000.0), (0.02, 6000.0)], dtype=[("time", float), ("op_speed", float)])
    r = simulate_fmu(fmu, stop_time=0.02, output_interval=1e-4, input=inputs,
                     output=["op_speed", "hsg_panel_u", "gr_contact", "ac_p"])
    assert len(r) == 201
    assert np.allclose(np.diff(r["time"]), 1e-4)
    # fmpy interpolates the input linearly and sets it before every step; the row at t holds
    # the value set at the start of the step that ended at t
    assert r["op_speed"][0] == pytest.approx(1000.0)
    assert 3475.0 - 1e-6 <= r["op_speed"][100] <= 3500.0 + 1e-6
    assert np.all(np.diff(r["op_speed"]) >= 0)
    assert np.all(np.isfinite(r["hsg_panel_u"]))


def test_simulate_with_defaults_and_parameters(fmu):
    # no output interval: fmpy uses the default experiment and doubles the step until there
    # are at most 1000 steps
    r = simulate_fmu(fmu, start_values={"hsg_k4": 1.6e8, "sol_method": 0}, output=["hsg_panel_u"])
    assert r["time"][-1] == pytest.approx(0.2)
    r = simulate_fmu(fmu, stop_time=0.01, step_size=1e-4, output_interval=1e-3,
                     start_values={"op_speed": 2000.0})
    assert len(r) == 11


def test_fmu_state_and_serialization_in_fmpy(fmu):
    from fmpy import extract, instantiate_fmu
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = extract(fmu)
    f = instantiate_fmu(unzipdir, md, fmi_type="CoSimulation")
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.exitInitializationMode()
    h = 1e-4
    for n in range(10):
        f.doStep(n * h, h)
    state = f.getFMUstate()
    blob = f.serializeFMUstate(state)
    for n in range(10, 20):
        f.doStep(n * h, h)
    want = f.getReal([vr["hsg_panel_u"], vr["ac_p"]])
    f.setFMUstate(f.deSerializeFMUstate(blob))
    for n in range(10, 20):
        f.doStep(n * h, h)
    assert f.getReal([vr["hsg_panel_u"], vr["ac_p"]]) == want
    f.freeFMUstate(state)
    f.terminate()
    f.freeInstance()


def _read_ref(ref_csv):
    return np.genfromtxt(ref_csv, delimiter=",", names=True)


def test_fmpy_reproduces_the_library_transient(fmu, ref_csv):
    ref = _read_ref(ref_csv)
    names = [n for n in ref.dtype.names if n != "time"]
    t_end = float(ref["time"][-1])
    h = float(ref["time"][1] - ref["time"][0])
    r = simulate_fmu(fmu, stop_time=t_end, output_interval=h, output=names,
                     start_values={"op_speed": 3000.0})
    assert len(r) == len(ref)
    for n in names:
        scale = max(np.max(np.abs(ref[n])), 1e-300)
        err = np.max(np.abs(r[n] - ref[n])) / scale
        assert err < 1e-6, f"{n}: relative deviation {err:.3e} from the library transient"


def test_exponential_method_in_fmpy_matches_the_library_transient(fmu, ref_csv):
    """sol_method = 2 (exponential, linear models) with one internal step per 1e-4 s
    communication step: the library's DOP853 reference to 1e-6 and the panel amplitude."""
    ref = _read_ref(ref_csv)
    names = ["hsg_panel_u", "gr_dte", "gr_mesh_force", "ac_p"]
    t_end = float(ref["time"][-1])
    h = float(ref["time"][1] - ref["time"][0])
    r = simulate_fmu(fmu, stop_time=t_end, output_interval=h, output=names,
                     start_values={"op_speed": 3000.0, "sol_method": 2, "sol_max_step": 1e-4})
    assert len(r) == len(ref)
    # the receiver source is interpolated between the node states (~4e-6 at this step)
    tolerance = {"ac_p": 2e-5}
    for n in names:
        scale = max(np.max(np.abs(ref[n])), 1e-300)
        err = np.max(np.abs(r[n] - ref[n])) / scale
        assert err < tolerance.get(n, 1e-6), f"{n}: relative deviation {err:.3e} from the library transient"


def _amplitude(t, y, f):
    """Least-squares amplitude of the component at frequency f (whole periods)."""
    a = np.column_stack([np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t), np.ones_like(t)])
    c, *_ = np.linalg.lstsq(a, y, rcond=None)
    return float(np.hypot(c[0], c[1]))


@pytest.mark.solver
def test_fmpy_steady_panel_amplitude_at_3000_rpm(fmu):
    f_m = 23 * 3000 / 60
    r = simulate_fmu(fmu, stop_time=0.3, output_interval=1e-5, output=["hsg_panel_u"],
                     start_values={"op_speed": 3000.0})
    periods = 100
    n = int(round(periods / f_m / 1e-5))
    amp = _amplitude(r["time"][-n:], r["hsg_panel_u"][-n:], f_m)
    assert amp == pytest.approx(1.3914e-7, rel=5e-4)
    # the exponential method at a 1e-4 s communication step (one internal step each)
    r = simulate_fmu(fmu, stop_time=0.3, output_interval=1e-4, output=["hsg_panel_u"],
                     start_values={"op_speed": 3000.0, "sol_method": 2, "sol_max_step": 1e-4})
    n = int(round(periods / f_m / 1e-4))
    e = _amplitude(r["time"][-n:], r["hsg_panel_u"][-n:], f_m)
    assert e == pytest.approx(amp, rel=1e-6)


def test_runup_example_runs(fmu, tmp_path):
    import pathlib
    import subprocess
    import sys
    root = pathlib.Path(__file__).resolve().parents[2]
    exe = root / "target/release/gearbox-nvh"
    if not exe.is_file():
        pytest.skip("target/release/gearbox-nvh not built")
    p = subprocess.run([sys.executable, str(root / "examples/fmpy_runup.py"), "--fmu", fmu, "--exe", str(exe),
                        "--duration", "0.05", "--rate", "20000", "--out-dir", str(tmp_path)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    for f in ["runup.csv", "runup.wav"]:
        assert (tmp_path / f).stat().st_size > 0
    import wave
    with wave.open(str(tmp_path / "runup.wav")) as w:
        assert w.getframerate() == 20000 and w.getnframes() >= 1000
