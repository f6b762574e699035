"""The static checker of fmu-manipulation-toolbox."""


def test_fmutool_check_reports_nothing(fmu, fmutool_check):
    out = fmutool_check(fmu)
    assert "This FMU seems to be compliant with FMI-2.0" in out, out
