"""`qcar.study` writes the program's report and returns its tables."""

from __future__ import annotations

import pandas as pd
import qcar


def test_the_study_writes_what_the_program_writes(cli, tmp_path):
    cli("study", "--out", str(tmp_path / "cli"), "--quiet")
    result = qcar.study(out=str(tmp_path / "py"))
    names = sorted(f for f, _ in result.files)
    for name in ["comparison.csv", "accuracy.csv", "study.json"]:
        assert name in names
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    assert (tmp_path / "py" / "report.html").exists()
    table = result.comparison
    assert isinstance(table, pd.DataFrame)
    expected = pd.read_csv(tmp_path / "cli" / "comparison.csv")
    pd.testing.assert_frame_equal(table, expected)
    assert len(result.accuracy) > 0
    assert "car" in result.text
