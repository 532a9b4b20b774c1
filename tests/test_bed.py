"""The bed: rained deeper than asked, struck off flat at its depth, settled (yade_scripts/packing.py)."""
from tests.conftest import ROOT
from yade_scripts import materials, packing


def test_bed_is_struck_off_flat_at_its_depth(yade_O, tmp_path, monkeypatch):
    monkeypatch.setattr(packing, "CACHE_DIR", tmp_path)
    mat = materials.load(ROOT / "tests/reference/quick-material.toml")
    mat["particles"]["d_mean_m"] = d = 0.02  # as the quick preset: a few seconds
    length, depth = 0.8, 0.16
    info = packing.make_bed(yade_O, mat, length, depth, 0.032, seed=3, log=lambda *a: None)
    tops = packing.column_tops(yade_O, 2 * d, length - 2 * d)
    assert info["struck_off"] > 0
    # no grain above the strike-off height (the second settling only lowers it), and no column
    # more than two grains below it: the hole an erased top grain leaves in a staggered packing
    assert max(tops) <= depth + 1e-9
    assert min(tops) >= depth - 2 * d
    assert depth - 0.6 * d < info["surface_m"] < depth
