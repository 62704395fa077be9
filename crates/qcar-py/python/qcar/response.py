"""One quarter car over one road: :func:`run` and its :class:`Response`."""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _qcar
from .roads import Road, Sine
from .roads import road as _parse_road
from .vehicle import Vehicle, _number

#: Every signal of a response: ``(name, symbol, unit, description)``, in column order.
SIGNALS: List[Tuple[str, str, str, str]] = [tuple(s) for s in _qcar.signals()]  # type: ignore[misc]
_UNITS = {s[0]: s[2] for s in SIGNALS}
_BY_SYMBOL = {s[1]: s[0] for s in SIGNALS}


class Response:
    """A simulated response: every signal on a common time grid.

    ``t`` is the output times (s); each signal is an attribute named as in
    :data:`SIGNALS` (``sprung_displacement`` in m, ``sprung_acceleration`` in m/s^2,
    ``tyre_force`` in N, ...), a read-only numpy array sharing the engine's memory.
    ``r["x1"]`` looks a signal up by name or symbol; ``units`` maps names to units.
    """

    __slots__ = ("_raw", "_metrics")

    #: SI unit of each signal (and ``t``), by name.
    units: Dict[str, str] = {"t": "s", **_UNITS}

    def __init__(self, raw: Any) -> None:
        self._raw = raw
        self._metrics: Optional[Dict[str, Any]] = None

    @property
    def t(self) -> np.ndarray:
        """Output times, s."""
        return self._raw.time()

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        return self._raw.signal(_BY_SYMBOL.get(name, name))

    def __getattr__(self, name: str) -> np.ndarray:
        if name in _UNITS:
            return self._raw.signal(name)
        raise AttributeError(f"Response has no attribute {name!r}")

    def __len__(self) -> int:
        return len(self._raw)

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | set(_UNITS))

    @property
    def engine_time(self) -> float:
        """Time the engine took for this run, s: building and validating the scenario
        and simulating (the Rust call, without the Python around it)."""
        return float(self._raw.engine_seconds())

    def summary(self) -> Dict[str, Any]:
        """What ``qcar run --json`` writes before its metrics: the model, road and
        solver, and each signal's ``min``, ``max``, ``peak`` (largest |value|),
        ``peak_time`` (s) and ``rms``, in the signal's unit."""
        return self._raw.summary()

    @property
    def metrics(self) -> Dict[str, Any]:
        """The ride metrics, as ``qcar run --json`` gives them: ``comfort`` (ISO 2631-1,
        Wk: ``a_w`` m/s^2, ``vdv`` m/s^1.75, ``mtvv``, crest factor), ``road_holding``
        (dynamic tyre load in N, lift-off) and ``travel`` (suspension working space, m,
        and settling)."""
        if self._metrics is None:
            self._metrics = self._raw.metrics("wk", "exact")
        return self._metrics

    def ride_metrics(self, weighting: str = "wk", method: str = "exact") -> Dict[str, Any]:
        """:attr:`metrics` with another ISO 2631-1 ``weighting`` (``"wk"`` or ``"wd"``)
        or weighting ``method`` (``"exact"``, by FFT, or ``"digital"``, the bilinear
        filter)."""
        return self._raw.metrics(weighting, method)

    def to_pandas(self) -> Any:
        """Every signal as a pandas DataFrame indexed by time: columns named
        ``name [unit]``, as the program's CSV, with ``attrs["units"]`` too."""
        import pandas as pd

        data = {f"{n} [{u}]": np.asarray(self._raw.signal(n)) for n, u in _UNITS.items()}
        df = pd.DataFrame(data, index=pd.Index(np.asarray(self.t), name="time [s]"))
        df.attrs["units"] = dict(self.units)
        return df

    def plot(self, signals: Optional[List[str]] = None, ax: Any = None) -> Any:
        """Plot signals against time with matplotlib (default: sprung and unsprung
        displacement over the road, sprung acceleration, suspension travel and tyre
        force, one panel per unit). Returns the figure."""
        import matplotlib.pyplot as plt

        names = signals or [
            "road",
            "sprung_displacement",
            "unsprung_displacement",
            "sprung_acceleration",
            "suspension_travel",
            "tyre_force",
        ]
        names = [_BY_SYMBOL.get(n, n) for n in names]
        units: List[str] = []
        for n in names:
            if n not in _UNITS:
                raise ValueError(f"invalid signal = {n}: expected one of {', '.join(_UNITS)}")
            if _UNITS[n] not in units:
                units.append(_UNITS[n])
        if ax is None:
            fig, axes = plt.subplots(
                len(units), 1, sharex=True, squeeze=False, figsize=(8, 2.2 * len(units))
            )
            axes = list(axes[:, 0])
        else:
            axes, fig = [ax] * len(units), ax.figure
        for n in names:
            a = axes[units.index(_UNITS[n])]
            a.plot(self.t, self[n], label=n)
            a.set_ylabel(f"[{_UNITS[n]}]")
            a.legend(loc="upper right", fontsize="small")
        axes[-1].set_xlabel("time [s]")
        d = self._raw.describe()
        axes[0].set_title(f"{d['road']}; {d['solver']}")
        return fig

    def __repr__(self) -> str:
        d = self._raw.describe()
        return f"<Response: {len(self)} samples, {d['road']}, {d['solver']}>"


def _optional(keyword: str, value: Any) -> Optional[float]:
    return None if value is None else _number(keyword, value)


#: The solver settings of a run that gives none (every one the scenario's default).
_DEFAULTS: Dict[str, Any] = dict.fromkeys(
    ["solver", "step", "rtol", "atol", "max_step", "duration", "output_step"]
)


def _solver(
    solver: Optional[str],
    step: Any,
    rtol: Any,
    atol: Any,
    max_step: Any,
    duration: Any,
    output_step: Any,
) -> Dict[str, Any]:
    if (
        solver is None
        and step is None
        and duration is None
        and output_step is None
        and rtol is None
        and atol is None
        and max_step is None
    ):
        return _DEFAULTS
    if solver is not None and not isinstance(solver, str):
        raise TypeError(f"solver must be a name (str), got {type(solver).__name__}")
    return {
        "solver": solver,
        "step": _optional("step", step),
        "rtol": _optional("rtol", rtol),
        "atol": _optional("atol", atol),
        "max_step": _optional("max_step", max_step),
        "duration": _optional("duration", duration),
        "output_step": _optional("output_step", output_step),
    }


def _vehicle(vehicle: Any) -> Vehicle:
    if isinstance(vehicle, Vehicle):
        return vehicle
    if vehicle is None:
        return Vehicle()
    if isinstance(vehicle, str):
        return Vehicle.preset(vehicle)
    if not isinstance(vehicle, Vehicle):
        raise TypeError(
            f"vehicle must be a qcar.Vehicle or a preset name, got {type(vehicle).__name__}"
        )
    return vehicle


def _road(road: Any) -> Road:
    if isinstance(road, Road):
        return road
    if road is None:
        return Sine()
    if isinstance(road, str):
        return _parse_road(road)
    if not isinstance(road, Road):
        raise TypeError(
            f"road must be a qcar.roads road or its text form, got {type(road).__name__}"
        )
    return road


def run(
    vehicle: Optional[Vehicle] = None,
    road: Optional[Road] = None,
    *,
    solver: Optional[str] = None,
    step: Optional[float] = None,
    duration: Optional[float] = None,
    output_step: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    max_step: Optional[float] = None,
    tyre: Optional[str] = None,
) -> Response:
    """Simulate ``vehicle`` (default: the study's car) over ``road`` (default: the
    study's sine road) and return its :class:`Response`.

    ``solver`` is ``"rk4"`` (default, fixed ``step``, s, default 0.005), ``"dopri5"``
    (adaptive: ``rtol``, ``atol`` in m and m/s, ``max_step`` in s) or ``"exact"`` (the
    linear model's exact propagator at ``step``); ``duration`` is the simulated time, s
    (default 5); ``output_step`` the interval between samples, s (default: the step);
    ``tyre`` (``"bilateral"`` or ``"unilateral"``) overrides the vehicle's tyre contact.
    Exactly what ``qcar run`` computes for the same inputs.

    Raises :class:`qcar.InvalidArgument` (``ValueError``) naming a bad keyword and
    :class:`qcar.DivergenceError` if the state diverges.
    """
    v = _vehicle(vehicle)
    if tyre is not None:
        v = v.replace(tyre=tyre)
    r = _road(road)
    raw = _qcar.run(
        v._args(), r._table(), _solver(solver, step, rtol, atol, max_step, duration, output_step)
    )
    return Response(raw)
