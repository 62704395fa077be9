"""qcar: quarter-car suspension ride dynamics on qcar's Rust engine.

>>> import qcar
>>> car = qcar.Vehicle.preset("car")
>>> r = qcar.run(car, qcar.roads.Sine(amplitude=0.15, omega=30.0))
>>> round(float(r.sprung_acceleration.max()), 2) > 0
True

Units are SI throughout (m, s, kg, N). See docs/python.md for the guide.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional

import numpy as np

from . import _qcar, roads
from ._errors import DivergenceError, InvalidArgument
from .response import SIGNALS, Response, run
from .roads import Road, road
from .sweep import METRICS, Design, pareto, sweep
from .vehicle import PARAMETERS, Vehicle, presets

__version__: str = _qcar.__version__

__all__ = [
    "DivergenceError",
    "InvalidArgument",
    "Vehicle",
    "presets",
    "PARAMETERS",
    "Road",
    "road",
    "roads",
    "run",
    "Response",
    "SIGNALS",
    "modes",
    "frf",
    "Design",
    "sweep",
    "pareto",
    "METRICS",
    "study",
    "StudyResult",
]


def modes(vehicle: Optional[Vehicle] = None) -> List[Dict[str, Any]]:
    """Body bounce and wheel hop of ``vehicle``'s linear part (default: the car): for
    each mode its ``name``, ``natural_frequency`` and ``damped_frequency`` (Hz),
    ``damping_ratio``, eigenvalue (1/s) and mode shape (amplitude, phase in degrees)."""
    from .response import _vehicle

    return _qcar.modes(_vehicle(vehicle)._args())


def frf(
    vehicle: Optional[Vehicle] = None,
    frequencies: Any = None,
    *,
    weighted: bool = False,
) -> Dict[str, np.ndarray]:
    """Transmissibilities of ``vehicle``'s linear part to road displacement at
    ``frequencies``, Hz (default: 200 log-spaced from 0.1 to 30), from its transfer
    functions: a dict of arrays, ``frequency`` (Hz), ``sprung_phase`` (deg),
    ``sprung_displacement`` (-), ``sprung_acceleration`` ((m/s^2)/m), with
    ``weighted`` the ISO 2631-1 Wk-weighted ``weighted_acceleration``,
    ``suspension_travel`` (-) and ``tyre_force`` (N/m). An undamped natural frequency,
    where the response is unbounded, is left out."""
    from .response import _vehicle

    if not isinstance(weighted, bool):
        raise TypeError(f"weighted must be True or False, got {weighted!r}")
    if frequencies is None:
        frequencies = np.geomspace(0.1, 30.0, 200)
    f = np.ascontiguousarray(frequencies, dtype=np.float64)
    if f.ndim != 1:
        raise ValueError(f"invalid frequencies: expected a 1-D array, got shape {f.shape}")
    columns, units = _qcar.frf(_vehicle(vehicle)._args(), f, weighted)
    frf.units = units  # type: ignore[attr-defined]
    return columns


class StudyResult:
    """What :func:`study` wrote: the folder, the report's path, each file with what it
    holds, the text summary and the tables as DataFrames."""

    def __init__(self, out: str, written: Dict[str, Any]) -> None:
        import os

        self.out = out
        self.report: str = str(written["report"])
        self.files: List[tuple] = [tuple(f) for f in written["files"]]
        self.text: str = written["text"]
        self._path = lambda name: os.path.join(out, name)

    def table(self, name: str) -> Any:
        """The table ``name`` (``comparison`` or ``accuracy``, the CSV files the study
        wrote) as a pandas DataFrame."""
        import pandas as pd

        names = [f for f, _ in self.files if f.endswith(".csv") and "/" not in f]
        file = f"{name}.csv"
        if file not in names:
            raise ValueError(
                f"invalid table = {name}: expected one of " + ", ".join(n[:-4] for n in names)
            )
        return pd.read_csv(self._path(file))

    @property
    def comparison(self) -> Any:
        """Peaks beside the study's reported values, per vehicle, road and signal."""
        return self.table("comparison")

    @property
    def accuracy(self) -> Any:
        """The study's fixed-step method against the reference, per case and signal."""
        return self.table("accuracy")

    def __repr__(self) -> str:
        return f"<StudyResult: {len(self.files) + 1} files in {self.out}, report {self.report}>"


def study(out: str = "qcar-study", config: Optional[str] = None) -> StudyResult:
    """Redo the reference study (or the study file ``config``, a path to its TOML) and
    write what ``qcar study`` writes into the folder ``out``: report.html, the tables
    (CSV, JSON), figures and time series. Returns a :class:`StudyResult` with the tables
    as DataFrames."""
    import os

    if not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"out must be a folder path, got {type(out).__name__}")
    text = None
    if config is not None:
        with open(config, encoding="utf-8") as f:
            text = f.read()
    written = _qcar.study(os.fspath(out), text)
    return StudyResult(os.fspath(out), written)
