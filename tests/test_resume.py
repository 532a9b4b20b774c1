"""Kill a short fill with SIGKILL at a random point, resume it, compare with an uninterrupted run.

Every checkpoint saves the scene and reloads it, in the uninterrupted run too, so a resumed
run follows the same trajectory; single-thread YADE is deterministic, so the force records
must be equal to the last bit (all columns but wall_s).
"""
import random
import signal
import subprocess
import time

import pandas as pd
import pytest

from tests.conftest import PY, ROOT, run_script, script_env

ARGS = [ROOT / "studies/fill.py", "--preset", "quick", "--no-figures"]


@pytest.mark.parametrize("mode", ["path", "free"])
def test_kill_and_resume_gives_the_same_force_record(tmp_path, mode):
    args = ARGS + ["--mode", mode]
    ref = run_script(args + ["--out", tmp_path / "ref"], tmp_path)
    assert ref.returncode == 0, ref.stderr[-2000:]
    seed = random.randrange(10**6)
    delay = random.Random(seed).uniform(0.0, 0.8)  # the quick fill has about 2 s left after its first checkpoint
    proc = subprocess.Popen([PY] + [str(a) for a in args] + ["--out", str(tmp_path / "cut")], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env=script_env(tmp_path))
    ckpt = tmp_path / "cut" / "checkpoint.json"
    t0 = time.time()
    while not ckpt.exists() and proc.poll() is None and time.time() - t0 < 120:
        time.sleep(0.05)
    time.sleep(delay)
    assert proc.poll() is None, "the run finished before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (tmp_path / "cut" / "meta.json").read_text().count('"complete": true')
    res = run_script(args + ["--out", tmp_path / "cut", "--resume"], tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    a = pd.read_csv(tmp_path / "ref" / "force.csv").drop(columns="wall_s")
    b = pd.read_csv(tmp_path / "cut" / "force.csv").drop(columns="wall_s")
    assert len(a) == len(b)
    pd.testing.assert_frame_equal(a, b, check_exact=True, obj=f"force.csv (kill seed {seed}, delay {delay:.2f} s)")
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "ref" / "overlap.csv"),
                                  pd.read_csv(tmp_path / "cut" / "overlap.csv"), check_exact=True)



STEP = {"motion": {"slow_from_m": 0.1, "slow_speed_m_s": 0.1}}  # quick: 200 mm/s, then 100 mm/s from 100 mm


def test_a_speed_step_started_from_another_fills_checkpoint_is_the_fill_run_from_its_start(tmp_path, monkeypatch,
                                                                                           yade_O):
    """The quick fill at constant speed keeps its 100 mm checkpoint (--keep-at) past its end; the fill
    that slows at 100 mm, started from that checkpoint (fill.start_from) and resumed, must equal to
    the last bit the same stepped fill run from its start, and its meta.json says where it started."""
    from yade_scripts import fill, packing
    monkeypatch.setattr(packing, "CACHE_DIR", tmp_path / "cache")
    quiet = dict(log=lambda *a: None)
    stepped = fill.load_config("quick", None, STEP)
    (tmp_path / "whole" / "kept-50mm").mkdir(parents=True)  # a former run's, in a folder run again with --force
    (tmp_path / "constant").mkdir()
    for name, cfg, keep in (("whole", stepped, ()), ("constant", fill.load_config("quick"), (100,))):
        fill.FillRun(cfg, tmp_path / name, keep_at_mm=fill.check_keep_at(cfg, keep), **quiet).run()
        yade_O.reset()
    assert not (tmp_path / "whole" / "kept-50mm").exists()
    kept = tmp_path / "constant" / "kept-100mm"
    assert not list((tmp_path / "constant").glob("checkpoint*")) and (kept / "checkpoint.json").exists()
    assert len(pd.read_csv(kept / "force.csv")) == 50 and not (kept / "pdr_100mm.csv").exists()
    for name in ("snap_150mm.csv", "pdr_100mm.csv"):  # as a source still running past its checkpoint would hold
        (kept / name).write_text("written after the checkpoint\n")
    elsewhere = fill.load_config("quick", None, STEP)
    elsewhere["material"]["source_file"] = "/another/clone/tests/reference/quick-material.toml"
    fill.start_from(kept, tmp_path / "forked", elsewhere)
    assert sorted(p.name for p in (tmp_path / "forked").iterdir()) == sorted(
        ["force.csv", "overlap.csv", "meta.json", "checkpoint.json", "checkpoint-000050.yade.gz", "snap_0mm.csv",
         "snap_100mm.csv"])  # only what the source had written by its checkpoint
    meta = fill.FillRun(stepped, tmp_path / "forked", **quiet).run(resume=True)
    assert meta["started_from"]["run"] == "../constant/kept-100mm" and meta["started_from"]["at_mm"] == pytest.approx(100.0)
    a, b = (pd.read_csv(tmp_path / n / "force.csv").drop(columns="wall_s") for n in ("whole", "forked"))
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    tables = sorted(p.name for p in (tmp_path / "whole").glob("*.csv") if p.name != "force.csv")
    assert tables == sorted(p.name for p in (tmp_path / "forked").glob("*.csv") if p.name != "force.csv")
    for name in tables:
        pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "whole" / name), pd.read_csv(tmp_path / "forked" / name),
                                      check_exact=True, obj=name)
    # what may not start from that checkpoint: a step before it, another setting; nothing is written
    for over, field in (({"motion": {"slow_from_m": 0.05, "slow_speed_m_s": 0.1}}, "drag speeds differ before"),
                        ({"run": {"dt_safety": 0.5}}, "its run.dt_safety differs")):
        with pytest.raises(fill.v.InputError, match=field):
            fill.start_from(kept, tmp_path / "refused", fill.load_config("quick", None, over))
        assert not (tmp_path / "refused").exists()
    with pytest.raises(fill.v.InputError, match="holds no checkpoint"):
        fill.start_from(tmp_path / "whole", tmp_path / "refused", stepped)
    for out in (kept, kept / "inside", tmp_path / "constant"):
        with pytest.raises(fill.v.InputError, match="--out"):
            fill.start_from(kept, out, stepped, force=True)
    with pytest.raises(fill.v.InputError, match="--out: .* not an empty folder"):
        fill.start_from(kept, tmp_path / "whole", stepped)
    for keep in ((75,), (150,), (0,)):  # not a checkpoint of the quick fill (every 50 mm, 150 mm of drag)
        with pytest.raises(fill.v.InputError, match="--keep-at"):
            fill.check_keep_at(stepped, keep)


def test_a_refused_start_from_leaves_out_as_it_was(tmp_path):
    """--start-from is checked before --out is prepared: with --force, a source without a checkpoint
    is refused in one line and --out keeps its files."""
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "force.csv").write_text("an earlier run's\n")
    (tmp_path / "src").mkdir()
    res = run_script(ARGS + ["--start-from", tmp_path / "src", "--out", tmp_path / "out", "--force"], tmp_path)
    assert res.returncode == 2 and "--start-from" in res.stderr and "holds no checkpoint" in res.stderr
    assert (tmp_path / "out" / "force.csv").read_text() == "an earlier run's\n"
