"""postproc/windows.py on synthetic force records with known window means, one still running."""
import pandas as pd
import pytest

from postproc import windows
from tests.conftest import ROOT, run_script


def record(folder, end_mm):
    folder.mkdir()
    d = pd.Series(range(1, end_mm + 1), dtype=float)
    pd.DataFrame({"disp_mm": d, "draft_N": d, "vertical_N": -d}).to_csv(folder / "force.csv", index=False)
    return folder


def test_window_means_of_a_complete_and_a_running_record(tmp_path):
    done, running = record(tmp_path / "done", 250), record(tmp_path / "running", 150)
    t = windows.windows([done, running], step_mm=100)
    assert list(t.index) == ["0-100", "100-200"]  # 200-250 is not a whole window of either
    assert t.loc["0-100", "done"] == pytest.approx(50.5) and t.loc["100-200", "done"] == pytest.approx(150.5)
    assert t.loc["0-100", "running"] == pytest.approx(50.5) and pd.isna(t.loc["100-200", "running"])
    assert windows.windows([done], 50, "vertical_N").loc["50-100", "done"] == pytest.approx(-75.5)


def test_the_command_refuses_a_folder_without_force_csv(tmp_path):
    record(tmp_path / "done", 120)
    res = run_script([ROOT / "postproc/windows.py", tmp_path / "done", "--csv", tmp_path / "w.csv"], tmp_path)
    assert res.returncode == 0 and pd.read_csv(tmp_path / "w.csv").done.iloc[0] == pytest.approx(50.5)
    res = run_script([ROOT / "postproc/windows.py", tmp_path / "done", tmp_path], tmp_path)
    assert res.returncode == 2 and "holds no force.csv" in res.stderr
    res = run_script([ROOT / "postproc/windows.py", tmp_path / "done", "--column", "x"], tmp_path)
    assert res.returncode == 2 and "--column" in res.stderr
