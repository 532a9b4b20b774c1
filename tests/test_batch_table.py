"""Batch tables in yade-batch's format run through the engine (studies/batch_table.py): no process
of the run listens on the network while it runs (the control shows that the poll sees the yade
launcher's servers), each line gives the records of the same options run alone, the table's
environment reaches the script, --scheduler sends the lines to a running Dask scheduler, and
calibration/independence.py runs its table's unfinished lines through it."""
import importlib.util
import json
import os
import subprocess
import time
from pathlib import Path

import psutil
import pytest

from studies.engine import Where
from tests.conftest import PY, ROOT, run_script, script_env

RUNNER = ROOT / "studies/batch_table.py"
MATERIAL = ROOT / "tests/reference/quick-material.toml"


def run_polling(args, cwd, period=0.05, timeout=300):
    """Run the batch-table runner with `args`, polling the listening TCP sockets of its whole process
    tree until it exits; return (exit status, its output, {(pid, address)} listening, polls, pids seen)."""
    with open(cwd / "runner.out", "w") as out:
        proc = subprocess.Popen([PY, str(RUNNER), *map(str, args)], cwd=cwd, stdout=out, stderr=subprocess.STDOUT,
                                env=script_env(cwd))
        root, listening, polls, pids, t0 = psutil.Process(proc.pid), set(), 0, set(), time.time()
        while proc.poll() is None and time.time() - t0 < timeout:
            try:
                tree = [root] + root.children(recursive=True)
            except psutil.NoSuchProcess:
                break
            for p in tree:
                try:
                    listening |= {(p.pid, f"{c.laddr.ip}:{c.laddr.port}") for c in p.connections("inet")
                                  if c.status == psutil.CONN_LISTEN}
                except (psutil.NoSuchProcess, psutil.ZombieProcess):
                    continue
                pids.add(p.pid)
            polls += 1
            time.sleep(period)
        proc.wait(timeout=timeout)
    return proc.returncode, (cwd / "runner.out").read_text(), listening, polls, pids


def test_cells_run_with_no_listener_and_give_the_records_of_lines_run_alone(tmp_path):
    """Two periodic simple shear cells (12 mean diameters, to 0.1 strain: a few seconds each), the
    table as GrainLearning writes one (quoted strings, `=`, comments)."""
    (tmp_path / "cells.table").write_text(
        "# two tiny periodic cells\n"
        "description material normal_stress seed out cell max_strain\n"
        f"cellA '{MATERIAL}' 2000 1 '{tmp_path / 'A'}' 12 0.1\n"
        f"cellB = 1000.0 2 '{tmp_path / 'B'}' = 0.1   # the material of the line above\n")
    rc, out, listening, polls, pids = run_polling(
        ["cells.table", ROOT / "calibration/simple_shear.py", "-j", "2", "--log", "logs/@.log"], tmp_path)
    assert rc == 0, out[-2000:]
    assert "no network listener" in out and "2 of 2 jobs done" in out
    assert polls >= 20 and len(pids) >= 3, (polls, pids)  # the runner and both jobs were polled while they ran
    assert listening == set(), listening
    for name, stress, seed in (("A", 2000, 1), ("B", 1000, 2)):
        assert "simple shear" in (tmp_path / f"logs/cell{name}.log").read_text()
        alone = run_script([ROOT / "calibration/simple_shear.py", "--material", MATERIAL, "--normal-stress", stress,
                            "--seed", seed, "--cell", 12, "--max-strain", 0.1, "--out", tmp_path / f"{name}-alone"],
                           tmp_path)
        assert alone.returncode == 0, alone.stderr[-2000:]
        assert (tmp_path / name / "shear.csv").read_bytes() == (tmp_path / f"{name}-alone/shear.csv").read_bytes()
        meta, meta_alone = (json.loads((tmp_path / d / "meta.json").read_text()) for d in (name, f"{name}-alone"))
        assert meta.pop("wall_s") > 0 and meta_alone.pop("wall_s") > 0
        for m in (meta, meta_alone):  # the work tree may turn dirty between the runs: the revision's the same
            m["git_revision"] = m["git_revision"].removesuffix("+dirty")
        assert meta == meta_alone


def test_the_poll_sees_the_yade_launchers_servers(tmp_path):
    """Control: a job under the yade launcher whose script does not close its servers is seen listening."""
    (tmp_path / "one.table").write_text("description\ncontrol\n")
    rc, out, listening, polls, _ = run_polling(
        ["one.table", ROOT / "tests/scripts/servers_left_open.py", "--executable", "yade"], tmp_path)
    assert rc == 0, out[-2000:]
    assert "the yade launcher opens an XMLRPC server" in out
    assert "started" in (tmp_path / "one.table.control.log").read_text()  # the default log: beside the table
    assert any(addr.rsplit(":", 1)[0] in ("0.0.0.0", "::") for _, addr in listening), listening


def test_scheduler_option_runs_the_lines_on_a_running_scheduler(tmp_path):
    """A Dask scheduler on loopback in this process; the runner connects to it and listens on nothing.
    The table's values and environment reach the script; a line that fails is reported and the run
    exits 1, the other line done."""
    from distributed import LocalCluster
    (tmp_path / "opts.table").write_text(
        "description material normal_stress seed out friction !OMP_NUM_THREADS\n"
        f"good '{MATERIAL}' 2000.0 3 '{tmp_path / 'good'}' 0.3 1\n"
        f"low = 10.0 4 '{tmp_path / 'low'}' = =\n")
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, host="127.0.0.1", scheduler_port=0,
                      protocol="tcp", dashboard_address="127.0.0.1:0", worker_dashboard_address="127.0.0.1:0") as cl:
        rc, out, listening, polls, _ = run_polling(
            ["opts.table", ROOT / "tests/scripts/table_options.py", "--scheduler", cl.scheduler_address,
             "--log", "%.log"], tmp_path)
    assert rc == 1, out[-2000:]
    assert f"Dask scheduler at {cl.scheduler_address}, 1 worker(s)" in out
    assert "line 2 (good): done" in out and "line 3 (low): FAILED" in out and "failed lines 3" in out
    assert "--normal-stress" in (tmp_path / "3.log").read_text()
    assert polls >= 3 and listening == set(), listening
    got = json.loads((tmp_path / "good/options.json").read_text())
    assert got["options"] == dict(material=str(MATERIAL), normal_stress=2000.0, seed=3, out=str(tmp_path / "good"),
                                  friction=0.3, force=False, kn=None, eta_roll=None, density=None)
    assert got["env"] == dict(YADE_BATCH=f"{tmp_path / 'opts.table'}:2", DISPLAY="", OMP_NUM_THREADS="1")
    assert got["cwd"] == str(tmp_path) and not (tmp_path / "low").exists()
    assert got["parent_pid"] == os.getpid()  # started by the cluster's worker (a thread of this process)


@pytest.mark.parametrize("args, message", [
    (["missing.table", "x.py"], "TABLE: "),
    (["bad.table", ROOT / "tests/scripts/table_options.py", "-l", "2,9"], "--lines: 9 is not one of 2"),
    (["bad.table", ROOT / "tests/scripts/table_options.py", "-l", "2-x"], "--lines: '2-x' is not a list"),
    (["bang.table", ROOT / "tests/scripts/table_options.py"], "table column !FOO: '!FOO' is not one of"),
    (["header.table", ROOT / "tests/scripts/table_options.py"], "TABLE: no lines to run in "),
], ids=["no-table", "no-line", "bad-lines", "bad-column", "no-lines"])
def test_bad_input_is_one_line_and_runs_nothing(tmp_path, args, message):
    (tmp_path / "bad.table").write_text(f"description out\nx '{tmp_path / 'x'}'\n")
    (tmp_path / "bang.table").write_text(f"description out !FOO\nx '{tmp_path / 'x'}' 1\n")
    (tmp_path / "header.table").write_text("description out\n")
    res = subprocess.run([PY, str(RUNNER), *map(str, args)], cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and res.stderr.startswith("error: " + message), res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and not (tmp_path / "x").exists()


def test_independence_runs_the_lines_whose_record_is_incomplete(tmp_path, capsys):
    spec = importlib.util.spec_from_file_location("independence", ROOT / "calibration/independence.py")
    independence = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(independence)
    line = ["cell12_seed1", f"'{MATERIAL}'", 2000.0, 1, f"'{tmp_path / 'cell12_seed1'}'", 12, 0.2, 0.1]
    independence.run_batch(tmp_path, "simple_shear", [line], Where(jobs=1))
    assert "line 2 (cell12_seed1): done" in capsys.readouterr().out
    assert (tmp_path / "simple_shear.table").read_text().startswith("description material normal_stress seed out cell")
    assert "simple shear 2000 Pa" in (tmp_path / "cell12_seed1.log").read_text()
    record = (tmp_path / "cell12_seed1/meta.json").stat().st_mtime_ns
    independence.run_batch(tmp_path, "simple_shear", [line], Where(jobs=1))  # complete: not run again
    assert capsys.readouterr().out == "" and (tmp_path / "cell12_seed1/meta.json").stat().st_mtime_ns == record


def test_independence_names_paths_under_the_working_directory_relative_to_it(tmp_path, monkeypatch):
    spec = importlib.util.spec_from_file_location("independence", ROOT / "calibration/independence.py")
    independence = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(independence)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    assert independence._named(tmp_path / "sub" / "box") == Path("sub/box")  # a committed table names no machine
    assert independence._named("sub/../sub/box") == Path("sub/box")
    assert independence._named(ROOT / "calibration") == ROOT / "calibration"  # outside: absolute, as the lines need
