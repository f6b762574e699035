"""Shared fixtures of the Python master tests.

Run from the Rust test suite (tests/python_masters.rs), which packages a fresh FMU from the
cdylib of the current build and passes its path in GNVH_FMU, and a reference CSV computed with
the library's own transient simulator in GNVH_REF_CSV.
"""
import os
import pathlib
import subprocess
import sys

import pytest


def _path(var):
    value = os.environ.get(var)
    if not value:
        pytest.skip(f"{var} not set: run through `cargo test --release --test python_masters`")
    p = pathlib.Path(value)
    assert p.is_file(), f"{var}={value} does not exist"
    return p


@pytest.fixture(scope="session")
def fmu():
    return str(_path("GNVH_FMU"))


@pytest.fixture(scope="session")
def ref_csv():
    return str(_path("GNVH_REF_CSV"))


def _fmutool_check(fmu):
    """Run fmu-manipulation-toolbox's `fmutool -check` on `fmu`; assert it exits with 0,
    reports no semantic error and prints no ERROR or WARNING line; return its output."""
    exe = pathlib.Path(sys.executable).with_name("fmutool")
    p = subprocess.run([str(exe), "-input", str(fmu), "-check"], capture_output=True, text=True)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out
    assert "No semantic error" in out, out
    bad = [l for l in out.splitlines() if l.startswith(("ERROR", "WARNING"))]
    assert bad == [], out
    return out


@pytest.fixture(scope="session")
def fmutool_check():
    """The static check of fmu-manipulation-toolbox, as a function of the FMU's path."""
    return _fmutool_check


def pytest_configure(config):
    config.addinivalue_line("markers", "solver: needs the real transient solver (issue 3)")
