"""No listening sockets during a project run; the control shows the launcher does open them."""
import json
import subprocess
import time

import pytest

from yade_scripts.runtime import listening_sockets
from tests.conftest import PY, ROOT


def poll_sockets(cmd, cwd, ready_text, timeout=300):
    """Start cmd; once `ready_text` is on its stdout, poll its listening sockets until it exits."""
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seen, polls, out = [], 0, []
    t0 = time.time()
    for line in proc.stdout:
        out.append(line)
        if ready_text in line:
            break
    while proc.poll() is None and time.time() - t0 < timeout:
        try:
            seen += listening_sockets(proc.pid)
            polls += 1
        except (FileNotFoundError, ProcessLookupError):
            break
        time.sleep(0.2)
    rest, _ = proc.communicate(timeout=timeout)
    return seen, polls, "".join(out) + (rest or ""), proc.returncode


@pytest.mark.parametrize("launcher", [["yade", "-n", "-x"], [PY]], ids=["yade-launcher", "plain-python"])
def test_fill_owns_no_listening_socket(tmp_path, launcher):
    cmd = launcher + [str(ROOT / "studies/fill.py"), "--preset", "quick", "--distance", "60",
                      "--out", str(tmp_path / "run"), "--no-figures"]
    seen, polls, out, rc = poll_sockets(cmd, tmp_path, "bed:")
    assert rc == 0, out[-2000:]
    assert polls >= 3, "the run ended before the sockets could be checked"
    assert seen == [], seen
    # the entry point started itself again on jemalloc (runtime.reexec_on_jemalloc), under either launcher
    assert json.loads((tmp_path / "run" / "meta.json").read_text())["malloc"] == "jemalloc"


def test_bare_launcher_run_does_listen(tmp_path):
    """Control: the same check finds the console (9000+) and XMLRPC (21000+) servers."""
    seen, polls, out, rc = poll_sockets(["yade", "-n", "-x", str(ROOT / "tests/scripts/servers_left_open.py")],
                                        tmp_path, "started")
    assert polls >= 3
    assert len(set(seen)) >= 2, out
