"""The static checker of fmu-manipulation-toolbox."""
import pathlib
import subprocess
import sys


def test_fmutool_check_reports_nothing(fmu):
    exe = pathlib.Path(sys.executable).with_name("fmutool")
    p = subprocess.run([str(exe), "-input", fmu, "-check"], capture_output=True, text=True)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out
    assert "This FMU seems to be compliant with FMI-2.0" in out, out
    assert "No semantic error" in out, out
    bad = [l for l in out.splitlines() if l.startswith(("ERROR", "WARNING"))]
    assert bad == [], out
