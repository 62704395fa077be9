"""Design sweeps through qcar's batch engine: :class:`Design` and :func:`sweep`."""

from __future__ import annotations

import json
import sys
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _qcar
from .response import _road, _solver, _vehicle
from .roads import Road
from .vehicle import Vehicle

#: The metrics a sweep can report: ``(name, unit, description)``.
METRICS: List[Tuple[str, str, str]] = [tuple(m) for m in _qcar.metrics()]  # type: ignore[misc]

#: Cases per batch call of the engine; a part of a design that starts at a multiple of
#: it gives exactly the rows of the whole sweep.
SLICE = 512


def _values(name: str, values: Any) -> List[Any]:
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise TypeError(
            f"grid['{name}'] must be a list or array of values, got {type(values).__name__}"
        )
    if isinstance(values, np.ndarray):
        return values.tolist()
    return list(values)


class Design:
    """A sweep, validated: a base vehicle and road (with ``solver``, ``step``,
    ``duration``), a design and the metrics to report.

    The design is a full grid, ``grid={"c1": [800, 1600], "road.omega": np.linspace(5,
    60, 12)}`` (every combination, the last axis varying fastest, in the dict's order),
    or a sample, ``sample="lhs"`` (or ``"random"``) of ``n`` points in ``ranges={"c1":
    (500, 3000)}`` with generator ``seed``. Any vehicle parameter (``ms``, ``k1``,
    ``c1``, ...) and any road field (``road.amplitude``, ``road.type``, ``road.class``,
    ``road.seed``, ...) may vary, in SI units. ``metrics`` are names from
    :data:`METRICS` (default: all). Everything is checked here, as ``qcar sweep``
    checks it; a bad value raises :class:`qcar.InvalidArgument` naming its keyword
    (``grid['c1']``, ``ranges['k1']``, ``n``).
    """

    def __init__(
        self,
        base: Union[Vehicle, str, None] = None,
        road: Union[Road, str, None] = None,
        *,
        grid: Optional[Mapping[str, Any]] = None,
        sample: Optional[str] = None,
        n: Optional[int] = None,
        seed: int = 0,
        ranges: Optional[Mapping[str, Tuple[float, float]]] = None,
        metrics: Optional[Sequence[str]] = None,
        solver: Optional[str] = None,
        step: Optional[float] = None,
        duration: Optional[float] = None,
        tyre: Optional[str] = None,
    ) -> None:
        vehicle = _vehicle(base)
        if tyre is not None:
            vehicle = vehicle.replace(tyre=tyre)
        if grid is not None and not isinstance(grid, Mapping):
            raise TypeError(f"grid must be a dict of name: values, got {type(grid).__name__}")
        if ranges is not None and not isinstance(ranges, Mapping):
            raise TypeError(
                f"ranges must be a dict of name: (low, high), got {type(ranges).__name__}"
            )
        if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer))):
            raise TypeError(f"n must be a whole number (int), got {type(n).__name__} {n!r}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise TypeError(f"seed must be a whole number >= 0 (int), got {seed!r}")
        if isinstance(metrics, str):
            metrics = [m.strip() for m in metrics.split(",")]
        self._inputs: Dict[str, Any] = dict(
            vehicle=vehicle,
            road=_road(road),
            solver=_solver(solver, step, None, None, None, duration, None),
            design=dict(
                grid=None if grid is None else [(str(k), _values(k, v)) for k, v in grid.items()],
                sample=sample,
                n=None if n is None else int(n),
                seed=int(seed),
                ranges=None
                if ranges is None
                else [(str(k), _range(k, v)) for k, v in ranges.items()],
            ),
            metrics=None if metrics is None else [str(m) for m in metrics],
        )
        self._plan = self._make_plan()

    def _make_plan(self) -> Any:
        i = self._inputs
        return _qcar.plan(
            i["vehicle"]._args(), i["road"]._table(), i["solver"], i["design"], i["metrics"]
        )

    def __getstate__(self) -> Dict[str, Any]:
        return self._inputs

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self._inputs = state
        self._plan = self._make_plan()

    def __len__(self) -> int:
        return len(self._plan)

    @property
    def columns(self) -> List[str]:
        """The columns of the rows: ``case``, each parameter, each metric, ``status``."""
        return list(self._plan.columns())

    @property
    def metrics(self) -> List[str]:
        """The metrics reported, in column order."""
        return list(self._plan.metrics())

    @property
    def params(self) -> List[str]:
        """The parameters varied, in column order."""
        return [p for p, _ in self._plan.params()]

    @property
    def units(self) -> Dict[str, str]:
        """SI unit of each vehicle-parameter and metric column."""
        return dict(json.loads(self._plan.units()))

    def record(self) -> str:
        """The plan's record (canonical JSON and its FNV-1a hash), as ``qcar sweep``
        stores it beside its rows."""
        return str(self._plan.record())

    def run(
        self,
        start: int = 0,
        end: Optional[int] = None,
        *,
        threads: Optional[int] = None,
        progress: Union[bool, Callable[[int, int], Any], None] = None,
        output: str = "pandas",
    ) -> Any:
        """Run cases ``start`` to ``end`` (default: all) and return their rows (see
        :func:`sweep` for ``threads``, ``progress`` and ``output``)."""
        if output not in ("pandas", "arrow", "numpy"):
            raise ValueError(f"invalid output = {output}: expected one of pandas, arrow, numpy")
        callback, close = _progress(progress, self)
        try:
            cols = self._plan.run(start, end, threads, callback)
        finally:
            close()
        if output == "numpy":
            return cols
        if output == "arrow":
            return _arrow(cols, self)
        return _pandas(cols, self)

    def __repr__(self) -> str:
        return f"<Design: {len(self)} cases, {', '.join(self.params)} -> {', '.join(self.metrics)}>"


def _range(name: str, v: Any) -> Tuple[float, float]:
    try:
        lo, hi = v
        return float(lo), float(hi)
    except (TypeError, ValueError):
        raise TypeError(
            f"ranges['{name}'] must be a pair (low, high) of numbers, got {v!r}"
        ) from None


def _progress(
    progress: Any, design: Design
) -> Tuple[Optional[Callable[[int, int], Any]], Callable[[], None]]:
    if progress is None or progress is False:
        return None, lambda: None
    if callable(progress):
        return progress, lambda: None
    try:
        from tqdm.auto import tqdm
    except ImportError:

        def line(done: int, total: int) -> None:
            print(f"\r{done}/{total} cases", end="", file=sys.stderr, flush=True)

        return line, lambda: print(file=sys.stderr)
    bar = tqdm(total=None, unit="cases", unit_scale=True, desc="qcar sweep")

    def update(done: int, total: int) -> None:
        bar.total = total
        bar.update(done - bar.n)

    return update, bar.close


def _names(pair: Tuple[np.ndarray, List[str]]) -> Any:
    import pandas as pd

    codes, categories = pair
    return pd.Categorical.from_codes(codes, categories=categories)


def _pandas(cols: Dict[str, Any], design: Design) -> Any:
    import pandas as pd

    data = {k: (_names(v) if isinstance(v, tuple) else v) for k, v in cols.items()}
    df = pd.DataFrame(data, copy=False)
    df.attrs["units"] = design.units
    return df


def _arrow(cols: Dict[str, Any], design: Design) -> Any:
    import pyarrow as pa

    ok = cols["status"][0] == 0
    arrays, names = [], []
    metrics = set(design.metrics)
    for k, v in cols.items():
        if isinstance(v, tuple):
            codes, categories = v
            a = pa.DictionaryArray.from_arrays(
                pa.array(codes, pa.int32()), pa.array(categories, pa.string())
            )
        elif k in metrics:
            # A diverged case's metrics are null, as in the program's Parquet file.
            a = pa.array(v, pa.float64(), mask=~ok)
        else:
            a = pa.array(v)
        arrays.append(a)
        names.append(k)
    table = pa.Table.from_arrays(arrays, names=names)
    return table.replace_schema_metadata(
        {
            "qcar.units": design._plan.units(),
            "qcar.plan": design.record(),
        }
    )


def sweep(
    base: Union[Design, Vehicle, str, None] = None,
    road: Union[Road, str, None] = None,
    *,
    threads: Optional[int] = None,
    progress: Union[bool, Callable[[int, int], Any], None] = None,
    output: str = "pandas",
    **design: Any,
) -> Any:
    """Run a design study through the batch engine and return one row per case.

    ``base`` is the vehicle every case starts from (a :class:`qcar.Vehicle` or a preset
    name; or a whole :class:`Design`), ``road`` the base road; the design keywords
    (``grid``, or ``sample``, ``n``, ``ranges`` and ``seed``; ``metrics``, ``solver``,
    ``step``, ``duration``, ``tyre``) are those of :class:`Design`. The rows are those
    ``qcar sweep`` writes for the same inputs, bit for bit: ``case``, the parameters,
    the metrics (SI units, in ``df.attrs["units"]``; NaN where a case diverged) and
    ``status`` (``ok`` or ``diverged at t = T s``).

    ``threads``: worker threads (default: every core). ``progress``: ``True`` for a
    progress bar (tqdm if installed), or a callable ``f(done, total)``. ``output``:
    ``"pandas"`` (a DataFrame, names as categoricals), ``"arrow"`` (a pyarrow Table, as
    the program's Parquet file) or ``"numpy"`` (a dict of arrays). The work runs with
    the GIL released; Ctrl-C raises KeyboardInterrupt within a fraction of a second.
    """
    if isinstance(base, Design):
        if design or road is not None:
            given = ", ".join([*design, *(["road"] if road is not None else [])])
            raise TypeError(f"sweep(design) takes no design keywords ({given})")
        return base.run(threads=threads, progress=progress, output=output)
    d = Design(base, road, **design)
    return d.run(threads=threads, progress=progress, output=output)


def pareto(rows: Any, x: str = "rms_tyre_load", y: str = "aw") -> Any:
    """The rows of a sweep (a DataFrame from :func:`sweep`) on the Pareto front of
    metrics ``x`` and ``y``, both lower is better, in increasing ``x``: the cases no
    other case beats on both, as ``qcar sweep --map`` marks them. Diverged cases are
    left out."""
    for name in (x, y):
        if name not in rows.columns:
            raise ValueError(
                f"invalid {'x' if name == x else 'y'} = {name}: expected a column "
                f"of the rows ({', '.join(map(str, rows.columns))})"
            )
    xs = np.ascontiguousarray(rows[x].to_numpy(dtype=np.float64))
    ys = np.ascontiguousarray(rows[y].to_numpy(dtype=np.float64))
    return rows.iloc[_qcar.pareto_front(xs, ys)]
