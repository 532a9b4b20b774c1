"""Bounded output: a scene that warns at every contact and step stays small on screen."""
import os
import subprocess

from tests.conftest import PY, ROOT

SCRIPT = str(ROOT / "tests/scripts/warn_every_step.py")


def test_warning_every_step_is_rate_limited():
    out = subprocess.run([PY, SCRIPT, "3000"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0
    total = len(out.stdout) + len(out.stderr)
    assert "done" in out.stdout
    assert total < 20_000, total
    assert "repeated stderr lines suppressed" in out.stderr


def test_control_unbounded_scene_floods():
    """Control: without the filter, a tenth of the steps already prints far more."""
    out = subprocess.run([PY, SCRIPT, "300"], capture_output=True, text=True, timeout=120,
                         env=dict(os.environ, UNBOUNDED="1"))
    assert len(out.stderr) > 200_000
