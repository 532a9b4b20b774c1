"""Presets: every one loads and passes the checks; the domain check's beds are the default's
with the length and depth (domain-large), the length only (domain-long) or the depth only
(domain-deep) 1.25 x the default's, and default-cut-long is the default on domain-long's bed cut
to length; the fill store names fills by their scene, and a fill that fails is one error."""
import pytest

from yade_scripts import fill


@pytest.mark.parametrize("name", fill.preset_names())
def test_preset_loads(name):
    assert fill.load_config(name)["preset"] == name


@pytest.mark.parametrize("name, scaled", [("domain-large", ("length_m", "depth_m")), ("domain-long", ("length_m",)),
                                          ("domain-deep", ("depth_m",))])
def test_domain_presets_are_the_default_on_a_bed_25_percent_larger(name, scaled):
    default, large = fill.load_config("default"), fill.load_config(name)
    for key in ("length_m", "depth_m"):
        assert large["bed"][key] == pytest.approx((1.25 if key in scaled else 1.0) * default["bed"][key])
    assert large["bed"]["seed"] == default["bed"]["seed"]
    for section in ("material", "bucket", "motion", "run"):
        assert large[section] == default[section]


def test_default_cut_long_is_the_default_on_the_long_bed_cut(tmp_path, monkeypatch):
    import shutil
    default, cut = fill.load_config("default"), fill.load_config("default-cut-long")
    assert cut["bed"].pop("cut_from") == {"preset": "domain-long", "length_m": fill.load_config("domain-long")["bed"]["length_m"]}
    assert {k: cut[k] for k in default if k != "preset"} == {k: default[k] for k in default if k != "preset"}
    # only the length may be cut: a bed cut from a deeper one is refused, naming the field
    for f in fill.PRESETS.glob("*.toml"):
        shutil.copy(f, tmp_path)
    (tmp_path / "cut-deep.toml").write_text('base = "default"\n[bed]\ncut_from = "domain-large"\n')
    (tmp_path / "cut-none.toml").write_text('base = "default"\n[bed]\ncut_from = "nowhere"\n')
    monkeypatch.setattr(fill, "PRESETS", tmp_path)
    for name in ("cut-deep", "cut-none"):
        with pytest.raises(fill.v.InputError, match="bed.cut_from"):
            fill.load_config(name)
    (tmp_path / "cut-long.toml").write_text('base = "domain-long"\n[bed]\ncut_from = "domain-long"\n')
    with pytest.raises(fill.v.InputError, match="bed.length_m"):
        fill.load_config("cut-long")


def test_fill_store_names_are_keyed_by_the_scene_not_the_preset_name():
    """studies/batch.run_name: the same scene under two preset names shares one folder; a
    changed seed, bed or material physics gets a new one; provenance does not count."""
    import copy

    from studies import batch
    mat = "calibration/materials/corn-no-rolling.toml"
    cfg = fill.load_config("default", mat, {"bed": {"seed": 3}})
    assert batch.run_name("default", mat, 3) == f"corn-no-rolling-s3-{batch.parameters_key(cfg)}"
    renamed = dict(copy.deepcopy(cfg), preset="another-name")
    renamed["material"]["calibration"] = {"date": "another day"}
    assert batch.parameters_key(renamed) == batch.parameters_key(cfg)
    for section, key, value in (("bed", "seed", 4), ("bed", "depth_m", 0.3), ("material", "name", "x")):
        changed = copy.deepcopy(cfg)
        changed[section][key] = value
        assert batch.parameters_key(changed) != batch.parameters_key(cfg)
    stiffer = copy.deepcopy(cfg)
    stiffer["material"]["contact"]["kn_N_m"] *= 1.01
    assert batch.parameters_key(stiffer) != batch.parameters_key(cfg)
    assert batch.run_name("domain-large", mat, 3) != batch.run_name("default", mat, 3)


def test_the_rig_preset_is_the_rig_speed_reference_fill():
    """The rig preset is the default at 10 mm/s: the same store folder as the reference's fills, and
    that of the committed reference (a change of its scene or material makes those another scene's)."""
    from studies import batch
    for mat in ("calibration/materials/corn-no-rolling.toml", "calibration/materials/corn-rolling.toml"):
        for seed in (1, 2, 3):
            assert batch.run_name("rig", mat, seed) == batch.run_name("default", mat, seed, speed_mm_s=10.0)
    assert batch.run_name("rig", "calibration/materials/corn-no-rolling.toml", 2) == "corn-no-rolling-s2-8d6226e47a"
    assert fill.load_config("rig")["motion"]["speed_m_s"] == 0.01


def test_fill_store_names_and_arguments_carry_the_time_step():
    """studies/batch: a fill at the preset's own time-step safety is the preset's fill (the
    time-step benchmark's fills are the studies' fills); another safety is another fill, and
    fill.py is told it."""
    from studies import batch
    own = fill.load_config("default")["run"]["dt_safety"]
    assert batch.run_name("default", seed=2, dt_safety=own) == batch.run_name("default", seed=2)
    assert batch.run_name("default", seed=2, dt_safety=own + 0.1) != batch.run_name("default", seed=2)
    args = batch.fill_args("default", seed=2, dt_safety=own + 0.1)
    assert args[args.index("--dt-safety") + 1] == own + 0.1
    assert "--dt-safety" not in batch.fill_args("default", seed=2)


def test_body_order_stored_is_spelt_by_its_absence_so_older_fills_keep_their_keys():
    """run.body_order: "stored" (the bed file's ids) leaves no trace in the parameters, so a fill
    stored before the option existed is still the store's "stored" fill; "space" (the default
    preset's) is another fill, fill.py is told it, and any other value is refused naming the field."""
    import copy

    from studies import batch
    space = fill.load_config("default")
    assert space["run"]["body_order"] == "space"
    stored = fill.load_config("default", None, {"run": {"body_order": "stored"}})
    assert "body_order" not in stored["run"]
    before = copy.deepcopy(space)
    del before["run"]["body_order"]  # the default's parameters before run.body_order existed (6a52349)
    assert batch.parameters_key(stored) == batch.parameters_key(before) != batch.parameters_key(space)
    assert batch.run_name("default", seed=2, body_order="space") == batch.run_name("default", seed=2)
    args = batch.fill_args("default", seed=2, body_order="stored")
    assert args[args.index("--body-order") + 1] == "stored"
    with pytest.raises(fill.v.InputError, match="run.body_order: 'random' is not one of stored, space"):
        fill.load_config("default", None, {"run": {"body_order": "random"}})


def test_a_failing_fill_is_one_error_naming_its_log(tmp_path):
    """studies/batch.fill: a fill that exits non-zero (here refused input, before YADE starts) raises
    a RuntimeError that names the fill, its exit status and log and quotes the log's last line,
    not a traceback of the subprocess call."""
    from studies import batch
    with pytest.raises(RuntimeError, match=r"fill bad failed \(exit 2; .*bad\.log\): error: --speed: -5\.0 is out of range"):
        batch.fill(tmp_path / "bad", ["--preset", "quick", "--speed", "-5", "--no-figures"])
    assert not (tmp_path / "bad").exists()


def test_runs_whose_names_differ_after_a_dot_have_their_own_log_and_lock(tmp_path):
    """batch.fill's log and lock are the run's name plus .log / .lock: Path.with_suffix made the kn
    x 0.25 and x 0.0625 fills of one material share one log and one lock, so that one waited."""
    from studies import batch
    for name in ("corn-kn-factor-0.25-s1-x", "corn-kn-factor-0.0625-s1-x"):
        with pytest.raises(RuntimeError, match=rf"{name}\.log"):
            batch.fill(tmp_path / name, ["--preset", "quick", "--speed", "-5", "--no-figures"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["corn-kn-factor-0.0625-s1-x.lock", "corn-kn-factor-0.0625-s1-x.log",
                                                          "corn-kn-factor-0.25-s1-x.lock", "corn-kn-factor-0.25-s1-x.log"]
