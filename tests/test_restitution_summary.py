"""postproc.restitution on a synthetic table with known answers (no YADE)."""
import pandas as pd
import pytest

from postproc import restitution


def table():
    rows = []
    for safety, es in ((0.4, [0.30, 0.34]), (1.6, [0.1, 1.3])):
        for k, e in enumerate(es):
            rows.append(dict(material="m", contact="grain-grain", radius_m=0.005, safety=safety, dt_s=1e-5 * safety,
                             phase=k / 2, restitution=e, target_restitution=0.32, contact_steps=10 / safety))
    return pd.DataFrame(rows)


def test_the_summary_gives_the_mean_its_error_and_the_range_over_the_phases():
    s = restitution.summary(table()).set_index("safety")
    assert s.loc[0.4, "mean"] == pytest.approx(0.32)
    assert s.loc[0.4, "mean_error_pct"] == pytest.approx(0.0, abs=1e-9)
    assert (s.loc[1.6, "lowest"], s.loc[1.6, "highest"]) == (0.1, 1.3)
    assert s.loc[1.6, "mean_error_pct"] == pytest.approx(100 * (0.7 / 0.32 - 1))
    assert s.loc[1.6, "phases"] == 2 and s.loc[1.6, "contact_steps"] == pytest.approx(6.25)


def test_the_rebuild_writes_the_summary_and_chart_from_the_table(tmp_path):
    table().to_csv(tmp_path / restitution.TABLE, index=False)
    restitution.rebuild(tmp_path)
    assert len(pd.read_csv(tmp_path / restitution.SUMMARY)) == 2
    assert (tmp_path / restitution.CHART).stat().st_size > 1000
