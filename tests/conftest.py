"""Test set-up: the project root and Debian's YADE on sys.path (pytest runs on /usr/bin/python3)."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from yade_scripts import runtime  # noqa: E402

runtime.import_yade()
PY = "/usr/bin/python3"


def run_script(args, cwd, timeout=600, yade=False, env=None):
    """Run a project script with Debian's Python (or the yade launcher), `env` added to its
    environment; return CompletedProcess."""
    cmd = (["yade", "-n", "-x"] if yade else [PY]) + [str(a) for a in args]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env=dict(script_env(cwd), **(env or {})))


def script_env(cwd):
    """Environment for a project script run from a test: its bed cache in the test's folder."""
    return dict(os.environ, CORN_DEM_CACHE=str(Path(cwd) / "cache"))


@pytest.fixture
def yade_O():
    """A clean YADE scene."""
    from yade import O
    O.reset()
    yield O
    O.reset()
