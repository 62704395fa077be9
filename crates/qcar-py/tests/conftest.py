"""Shared fixtures: the `qcar` program of the same checkout, to compare answers with."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli() -> Any:
    """Run the `qcar` program (built here if needed) and return its stdout."""
    exe = os.environ.get("QCAR_CLI")
    if not exe:
        subprocess.run(["cargo", "build", "-q", "-p", "qcar-cli"], cwd=ROOT, check=True)
        target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
        exe = str(target / "debug" / "qcar")

    def run(*args: str, cwd: Any = None) -> str:
        out = subprocess.run([exe, *args], capture_output=True, text=True, cwd=cwd)
        assert out.returncode == 0, out.stderr
        return out.stdout

    run.json = lambda *args: json.loads(run(*args))  # type: ignore[attr-defined]
    return run


def read_csv_exact(path: Any) -> Any:
    """A CSV file of the program as a DataFrame, every number read by Python's own
    float() (exact round trip on any pandas version), empty cells as NaN."""
    import numpy as np
    import pandas as pd

    df = pd.read_csv(path, dtype=str, keep_default_na=False)
    for c in df.columns:
        try:
            values = [float(x) if x != "" else np.nan for x in df[c]]
        except ValueError:
            continue
        whole = all(x != "" and "." not in x and "e" not in x.lower() for x in df[c])
        df[c] = np.array(values, dtype=np.int64 if whole and c == "case" else np.float64)
    return df
