"""The oedometer-stiffness benchmark's table (benchmarks/stiffness_oedometer.py) on synthetic tests
with known answers, and its refusal of factors it cannot read."""
import pandas as pd
import pytest

from benchmarks import stiffness_oedometer as bench
from tests.conftest import ROOT, run_script


def table():
    rows = []
    for factor, gain in ((1.0, 1.0), (0.25, 0.4)):
        for seed, m in zip((1, 2, 3), (3.0e6, 3.1e6, 2.9e6)):
            rows.append(dict(material="m", kn_factor=factor, seed=seed, kn_N_m=8e4 * factor, M_Pa=m * gain,
                             K0=0.4 + 0.01 * seed, bulk_density_kg_m3=780.0, peak_strain=0.03 / gain, run=f"r{seed}"))
    return pd.DataFrame(rows)


def test_the_modulus_is_paired_against_kn_x_1():
    s = bench.summary(table()).set_index("kn_factor")
    assert list(s.index) == [1.0, 0.25]
    assert s.loc[0.25, "M_ratio"] == pytest.approx(0.4) and s.loc[0.25, "M_ratio_95"] == pytest.approx(0.0, abs=1e-12)
    assert s.loc[1.0, "M_ratio"] == 1.0 and s.loc[0.25, "M_Pa"] == pytest.approx(1.2e6)
    assert s.loc[0.25, "K0"] == pytest.approx(0.42) and s.loc[0.25, "seeds"] == 3


@pytest.mark.parametrize("args, field", [(["--factors", "0.25"], "1 among the factors"), (["--factors", "1", "1"], "give each once"),
                                         (["--factors", "1", "2"], "--factors")])
def test_bad_factors_are_refused(tmp_path, args, field):
    res = run_script([ROOT / "benchmarks/stiffness_oedometer.py", *args, "--out", tmp_path / "o", "--runs", tmp_path],
                     tmp_path)
    assert res.returncode == 2 and field in res.stderr and not (tmp_path / "o").exists()
