"""Issue 5 item 5 (third bullet) and item 6: the LTCA descriptor packaged into an FMU runs in
fmpy, and streaming the same TE and mesh stiffness through `gr_te_ext`/`gr_km_ext` (source
`gr_excitation_source = 2`) reproduces the FMU's internal table within the error of fmpy's input
interpolation.

The stream (GNVH_LTCA_STREAM_CSV, written by tests/python_masters.rs with the library's
descriptor evaluation) holds e(t) (TE of the table plus the tooth-indexed errors and runout) and
k_m(t) along the rigid kinematics at 3000 rpm, 5 kN, every 6.25 us. fmpy sets an input at each
communication point t_c to its value there; without input derivatives the FMU holds it over the
step (zero-order hold: input error <= h max|u'|, first order in h); with
`set_input_derivatives=True` fmpy also passes the slope of the input table ending at t_c and the
FMU extrapolates linearly (input error <= h^2 max|u''| / 2 + h max|u'' * 6.25us| ~ second order).
"""
import os
import pathlib

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

SPEED, LOAD = 3000.0, 5000.0
T_END = 0.01
WINDOW = 0.004  # compare after the start transient of the two runs has decayed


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
