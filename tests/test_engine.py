"""Fills as tasks of the engine (studies/engine.py behind the store of studies/batch.py): three quick
fills run here by default with no listener; the same fills on a loopback Dask cluster of two
worker processes, one worker killed with SIGKILL mid-fill, give the same records (its fill run
again, resumed from its checkpoint) and leave nothing listening; the Slurm path writes its job
script before submitting anything and listens on loopback only."""
import json
import os
import shutil
import signal
import sys
import threading
import time

import pandas as pd
import psutil
import pytest

from studies import batch, engine
from tests.conftest import ROOT
from yade_scripts.validate import InputError

JOBS = {seed: dict(preset="quick", seed=seed, distance_mm=120) for seed in (1, 2, 3)}
"""quick fills of 120 mm: about 2 s of drag each here, checkpoints at 50 and 100 mm"""
LOOPBACK = ("127.0.0.1", "::1")


def listening():
    """Return {(pid, ip, port)} of the TCP sockets in LISTEN state of this process and its children."""
    me = psutil.Process()
    found = set()
    for p in [me] + me.children(recursive=True):
        try:
            found |= {(p.pid, c.laddr.ip, c.laddr.port) for c in p.connections("inet") if c.status == psutil.CONN_LISTEN}
        except (psutil.NoSuchProcess, psutil.ZombieProcess):
            pass
    return found


class Poll(threading.Thread):
    """Collect listening() every 50 ms until stopped."""

    def __init__(self):
        super().__init__(daemon=True)
        self.seen, self.polls, self.halt = set(), 0, threading.Event()

    def run(self):
        while not self.halt.is_set():
            self.seen |= listening()
            self.polls += 1
            time.sleep(0.05)


def kill_worker_mid_fill(runs, said):
    """Wait for the first checkpoint of a fill in `runs`, then SIGKILL the worker process running it;
    record in `said` the fill's folder, the fill's pid and the worker's."""
    t0 = time.time()
    while time.time() - t0 < 120:
        for ckpt in runs.glob("*/checkpoint.json"):
            run, fill = str(ckpt.parent), None
            for p in psutil.Process().children(recursive=True):
                try:
                    if run in p.cmdline() and "studies/fill.py" in " ".join(p.cmdline()):
                        fill = p
                        break
                except psutil.NoSuchProcess:
                    continue
            if fill is None:
                continue
            worker = fill.parent()
            assert worker.pid != os.getpid() and "multiprocessing" in " ".join(worker.cmdline())
            worker.send_signal(signal.SIGKILL)
            said.update(run=ckpt.parent, fill=fill, worker=worker.pid)
            return
        time.sleep(0.02)


def records(run):
    """Return the fill's CSV records (wall_s dropped) and meta.json (wall_s dropped, the revision without
    +dirty: the shared work tree may turn dirty between runs)."""
    csvs = {p.name: pd.read_csv(p).drop(columns="wall_s", errors="ignore") for p in sorted(run.glob("*.csv"))}
    meta = json.loads((run / "meta.json").read_text())
    meta.pop("wall_s")
    meta["git_revision"] = meta["git_revision"].removesuffix("+dirty")
    return csvs, meta


def test_fills_survive_a_killed_worker_on_a_loopback_cluster_with_the_records_of_a_local_run(tmp_path):
    from distributed import LocalCluster
    poll = Poll()
    poll.start()
    ref = batch.store(JOBS, tmp_path / "ref")  # the default: Dask threads here, one fill per core
    poll.halt.set()
    poll.join()
    assert poll.polls >= 10 and poll.seen == set(), poll.seen
    said = {}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", scheduler_port=0,
                      protocol="tcp", dashboard_address="127.0.0.1:0", worker_dashboard_address="127.0.0.1:0") as cl:
        up = listening()
        assert up and all(ip in LOOPBACK for _, ip, _ in up), up
        killer = threading.Thread(target=kill_worker_mid_fill, args=(tmp_path / "cut", said), daemon=True)
        killer.start()
        cut = batch.store(JOBS, tmp_path / "cut", engine.Where(scheduler=cl.scheduler_address))
        killer.join()
    assert said, "no fill was caught between its first checkpoint and its end"
    assert not said["fill"].is_running() or said["fill"].status() == psutil.STATUS_ZOMBIE  # died with its worker
    log = engine.beside(said["run"], ".log").read_text()
    assert "resumed at" in log, log[-2000:]
    for seed in JOBS:
        assert cut[seed].name == ref[seed].name
        (a_csv, a_meta), (b_csv, b_meta) = records(ref[seed]), records(cut[seed])
        assert list(a_csv) == list(b_csv) and "force.csv" in a_csv
        for name in a_csv:
            pd.testing.assert_frame_equal(a_csv[name], b_csv[name], check_exact=True, obj=f"seed {seed} {name}")
        assert a_meta == b_meta
        assert not list(cut[seed].glob("checkpoint*"))
    left = listening()
    assert left == set(), left


def test_local_tasks_start_in_the_order_given_and_return_in_it():
    started = []
    calls = [(started.append, i) for i in range(40)]  # unnamed, Dask would start these in a random order
    engine.run(calls, engine.Where(jobs=1), say=lambda _: None)
    assert started == list(range(40))
    assert engine.run([(abs, -i) for i in range(5)], engine.Where(jobs=2), say=lambda _: None) == list(range(5))


def test_slurm_job_script_is_written_first_and_the_scheduler_listens_on_loopback(tmp_path):
    cfg = tmp_path / "slurm.toml"
    shutil.copy(ROOT / "studies/slurm-example.toml", cfg)
    said = []
    with engine.slurm_cluster(cfg, said.append) as cluster:
        script = (tmp_path / "slurm.sbatch").read_text()
        up = listening()
        address = cluster.scheduler_address
    assert up and all(ip in LOOPBACK for _, ip, _ in up), up
    assert listening() == set()
    assert address.startswith("tcp://127.0.0.1:") and f"listening on {address}" in said[0] and "loopback" in said[0]
    lines = script.splitlines()
    for directive in ("-p normal", "-A mygroup", "-n 1", "--cpus-per-task=8", "-t 08:00:00"):
        assert f"#SBATCH {directive}" in lines, script
    assert any(ln.startswith("#SBATCH --mem=") for ln in lines)
    assert f"export PYTHONPATH={ROOT}" in lines and "export OMP_NUM_THREADS=1" in lines
    worker = next(ln for ln in lines if "distributed.cli.dask_worker" in ln).split()
    assert worker[:3] == [sys.executable, "-m", "distributed.cli.dask_worker"] and worker[3] == address
    assert worker[worker.index("--nthreads") + 1] == "1" and worker[worker.index("--nworkers") + 1] == "8"
    assert "--nanny" in worker  # a lost worker process is started again in its job


@pytest.mark.parametrize("text, message", [
    ("cores = 8\nmemory = '16GB'\nqueues = 'x'\n", r"--slurm\.queues: unknown key"),
    ("memory = '16GB'\n", "has no cores"),
    ("cores = 0\nmemory = '16GB'\n", "--slurm cores: 0 is out of range"),
    ("cores = 8\nmemory = '16GB'\njob_extra = '--qos=long'\n", "--slurm job_extra: "),
], ids=["unknown-key", "no-cores", "zero-cores", "extra-not-a-list"])
def test_a_bad_slurm_file_is_one_error(tmp_path, text, message):
    (tmp_path / "s.toml").write_text(text)
    with pytest.raises(InputError, match=message):
        engine.slurm_config(tmp_path / "s.toml")
    assert not (tmp_path / "s.sbatch").exists()


FAKE_TEST = """import argparse, json, os, sys
ap = argparse.ArgumentParser()
for o in ("--material", "--out", "--seed", "--rate"):
    ap.add_argument(o)
ap.add_argument("--force", action="store_true")
a = ap.parse_args()
if a.rate == "bad":
    sys.exit("no such rate")
sys.path.insert(0, {root!r})
from yade_scripts import materials
os.makedirs(a.out, exist_ok=True)
json.dump(dict(complete=True, seed=int(a.seed), rate=a.rate, material=materials.load(a.material)),
          open(os.path.join(a.out, "meta.json"), "w"))
open(os.path.join(os.path.dirname(a.out), "calls"), "a").write("x")
"""


def test_a_stored_test_is_reused_only_for_the_same_material_seed_and_values(tmp_path):
    script = tmp_path / "fake.py"
    script.write_text(FAKE_TEST.format(root=str(ROOT)))
    mat, other = ROOT / "calibration/materials/corn-no-rolling.toml", ROOT / "calibration/materials/corn-rolling.toml"
    folder = tmp_path / "runs" / "t-rate-0.05-s1"
    calls = lambda: len((tmp_path / "runs" / "calls").read_text())  # noqa: E731
    assert engine.stored_test(script, mat, 1, folder, ["--rate", "0.05"], {"rate": "0.05"})["seed"] == 1
    assert engine.stored_test(script, mat, 1, folder, ["--rate", "0.05"], {"rate": "0.05"}) and calls() == 1
    engine.stored_test(script, mat, 2, folder, ["--rate", "0.05"], {"rate": "0.05"})  # another seed
    engine.stored_test(script, mat, 2, folder, ["--rate", "0.2"], {"rate": "0.2"})  # another value
    engine.stored_test(script, other, 2, folder, ["--rate", "0.2"], {"rate": "0.2"})  # another material
    assert calls() == 4 and (tmp_path / "runs" / "t-rate-0.05-s1.log").exists()
    with pytest.raises(RuntimeError, match=r"t-rate-0.05-s1 failed \(exit 1; .*t-rate-0.05-s1.log\)"):
        engine.stored_test(script, mat, 2, folder, ["--rate", "bad"], {"rate": "bad"})
