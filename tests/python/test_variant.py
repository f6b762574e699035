"""Any model file packages into a valid FMU: a structurally different variant (bearing with
clearance, damper, more harmonics, a second receiver) passes fmpy and fmutool and runs."""
import os
import pathlib
import subprocess
import sys

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu


@pytest.fixture(scope="module")
def variant():
    p = os.environ.get("GNVH_VARIANT_FMU")
    if not p:
        pytest.skip("GNVH_VARIANT_FMU not set")
    return p


def test_variant_validates_and_runs(variant):
    assert validate_fmu(variant) == []
    md = read_model_description(variant)
    assert md.coSimulation.modelIdentifier == "GearboxVariant"
    names = {v.name for v in md.modelVariables}
    for n in ["brg_seat_k", "brg_seat_clearance", "brg_seat_exponent", "hsg_d", "gr_te_amp[3]",
              "gr_km_phase[2]", "ac_far_distance"]:
        assert n in names, n
    exe = pathlib.Path(sys.executable).with_name("fmutool")
    p = subprocess.run([str(exe), "-input", variant, "-check"], capture_output=True, text=True)
    assert "No semantic error" in p.stdout + p.stderr, p.stdout + p.stderr
    r = simulate_fmu(variant, stop_time=0.005, output_interval=1e-4)
    assert len(r) == 51
