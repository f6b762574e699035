"""The cross-check export: fmpy's cross-check validator and a re-simulation of each FMU inside
the cross-check tolerance band of its reference."""
import os
import pathlib

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.cross_check import validate_result
from fmpy.cross_check.validate_vendor_repo import read_csv, validate_repo, validate_test_fmu
from fmpy.util import read_ref_opt_file


def _model_dirs():
    root = os.environ.get("GNVH_CROSS_CHECK")
    if not root:
        pytest.skip("GNVH_CROSS_CHECK not set")
    dirs = sorted(p.parent for p in pathlib.Path(root).glob("fmus/2.0/cs/linux64/*/*/*/*.fmu"))
    assert len(dirs) >= 3, dirs
    return root, dirs


def test_cross_check_tree_passes_fmpys_validator():
    root, dirs = _model_dirs()
    for d in dirs:
        assert validate_test_fmu(str(d)) == [], d
    fmu_count, _, problems = validate_repo(root)
    assert problems == []
    assert fmu_count == len(dirs)
    names = {d.name for d in dirs}
    assert {"GearboxNVH", "GearboxNVH_Backlash", "GearboxNVH_RunUp"} <= names
    assert (pathlib.Path(root) / "fmus/2.0/cs/linux64/GearboxNVH").is_dir()


def test_each_fmu_reproduces_its_reference_within_the_band():
    _, dirs = _model_dirs()
    for d in dirs:
        name = d.name
        opts = read_ref_opt_file(str(d / f"{name}_ref.opt"))
        ref = read_csv(str(d / f"{name}_ref.csv"))
        inp = d / f"{name}_in.csv"
        inputs = read_csv(str(inp)) if inp.is_file() else None
        result = simulate_fmu(
            str(d / f"{name}.fmu"),
            start_time=opts["StartTime"],
            stop_time=opts["StopTime"],
            output_interval=opts["StepSize"],
            input=inputs,
            output=list(ref.dtype.names[1:]),
        )
        problem = validate_result(result, ref, opts["StartTime"], opts["StopTime"])
        assert not problem, f"{name}: {problem}"
        # and closely: the same solver on the same grid; fmpy's input interpolation differs
        # from the reference's in the last bits, which shifts the run-up's phase slightly
        for col in ref.dtype.names[1:]:
            scale = max(np.max(np.abs(ref[col])), 1e-300)
            dev = np.max(np.abs(result[col] - ref[col])) / scale
            assert dev <= 1e-5, f"{name}.{col}: relative deviation {dev:.2e}"


@pytest.mark.solver
def test_backlash_case_loses_contact():
    _, dirs = _model_dirs()
    d = next(d for d in dirs if d.name == "GearboxNVH_Backlash")
    ref = read_csv(str(d / "GearboxNVH_Backlash_ref.csv"))
    assert np.any(ref["gr_contact"] != 1), "no contact loss in the backlash case"
