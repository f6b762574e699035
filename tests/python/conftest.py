"""Shared fixtures of the Python master tests.

Run from the Rust test suite (tests/python_masters.rs), which packages a fresh FMU from the
cdylib of the current build and passes its path in GNVH_FMU, and a reference CSV computed with
the library's own transient simulator in GNVH_REF_CSV.
"""
import os
import pathlib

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


def pytest_configure(config):
    config.addinivalue_line("markers", "solver: needs the real transient solver (issue 3)")
