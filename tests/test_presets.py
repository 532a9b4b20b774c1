"""Presets: every one loads and passes the checks; the domain check's bed is 1.25 x the default's."""
import pytest

from yade_scripts import fill


@pytest.mark.parametrize("name", fill.preset_names())
def test_preset_loads(name):
    assert fill.load_config(name)["preset"] == name


def test_domain_large_is_the_default_on_a_bed_25_percent_larger():
    default, large = fill.load_config("default"), fill.load_config("domain-large")
    for key in ("length_m", "depth_m"):
        assert large["bed"][key] == pytest.approx(1.25 * default["bed"][key])
    for section in ("material", "bucket", "motion", "run"):
        assert large[section] == default[section]
