"""libcosim (libcosimpy) as a master: it sets parameters before fmi2SetupExperiment and reads
every variable after every step."""
import numpy as np
import pytest
from fmpy import read_model_description
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

NS = 1_000_000_000


def _run(fmu, t_end, h, real_start=None, observe=("hsg_panel_u",)):
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ex = CosimExecution.from_step_size(step_size=int(round(h * NS)))
    slave = CosimLocalSlave(fmu_path=fmu, instance_name="gearbox")
    idx = ex.add_local_slave(local_slave=slave)
    assert idx >= 0
    for name, value in (real_start or {}).items():
        assert ex.real_initial_value(slave_index=idx, variable_reference=vr[name], value=value)
    observer = CosimObserver.create_time_series()
    ex.add_observer(observer=observer)
    for name in observe:
        observer.start_time_series(idx, value_reference=vr[name], variable_type=CosimVariableType.REAL)
    last = CosimObserver.create_last_value()
    ex.add_observer(observer=last)
    manip = CosimManipulator.create_override()
    ex.add_manipulator(manipulator=manip)
    assert ex.simulate_until(target_time=int(round(t_end * NS)))
    return ex, idx, vr, observer, last


def test_libcosim_runs_the_default_fmu(fmu):
    ex, idx, vr, _, last = _run(fmu, 0.01, 1e-4, {"hsg_k4": 1.5e8, "op_speed": 3000.0})
    names = [v.name.decode() for v in ex.slave_variables(idx)]
    assert "hsg_panel_u" in names and "op_speed" in names
    vals = last.last_real_values(slave_index=idx, variable_references=[vr["hsg_panel_u"], vr["op_speed"]])
    assert np.all(np.isfinite(vals))
    assert vals[1] == pytest.approx(3000.0)
    assert ex.status().current_time == int(round(0.01 * NS))


@pytest.mark.solver
def test_libcosim_steady_panel_amplitude_at_3000_rpm(fmu):
    h = 1e-5
    ex, idx, vr, _, last = _run(fmu, 0.2, h, {"op_speed": 3000.0})
    f_m = 23 * 3000 / 60
    n = int(round(100 / f_m / h))
    t, y = [], []
    for _ in range(n):
        assert ex.step(1)
        t.append(ex.status().current_time / NS)
        y.append(last.last_real_values(slave_index=idx, variable_references=[vr["hsg_panel_u"]])[0])
    t, y = np.array(t), np.array(y)
    a = np.column_stack([np.cos(2 * np.pi * f_m * t), np.sin(2 * np.pi * f_m * t), np.ones_like(t)])
    c, *_ = np.linalg.lstsq(a, y, rcond=None)
    assert float(np.hypot(c[0], c[1])) == pytest.approx(1.3914e-7, rel=5e-4)
