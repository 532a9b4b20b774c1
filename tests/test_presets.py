"""Presets: every one loads and passes the checks; the domain check's beds are the default's
with the length and depth (domain-large), the length only (domain-long) or the depth only
(domain-deep) 1.25 x the default's."""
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
