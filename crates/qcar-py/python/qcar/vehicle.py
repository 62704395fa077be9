"""Vehicles: a preset, its force laws and tyre contact, and parameter values over it."""

from __future__ import annotations

import json
import numbers
from typing import Any, Dict, List, Optional, Tuple

from . import _qcar

#: Every vehicle parameter, in display order: ``(name, unit, description)``.
PARAMETERS: List[Tuple[str, str, str]] = [tuple(p) for p in _qcar.parameters()]  # type: ignore[misc]
_NAMES = [p[0] for p in PARAMETERS]


def _number(keyword: str, value: Any) -> float:
    """``value`` as a float, or a TypeError naming ``keyword``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{keyword} must be a number, got {type(value).__name__} {value!r}")
    return float(value)


#: The strut's element tables a vehicle takes, as keywords, from the library's registry
#: (see ``docs/elements.md``).
ELEMENTS: Tuple[str, ...] = tuple(k["name"] for k in _qcar.element_kinds())


def _element(keyword: str, value: Any) -> Optional[Dict[str, Any]]:
    """An element table: a dict of its fields (``points`` as a list of pairs)."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise TypeError(
            f"{keyword} must be a dict of its fields, got {type(value).__name__} {value!r}"
        )
    fields: Dict[str, Any] = {}
    for k, v in value.items():
        if not isinstance(k, str):
            raise TypeError(f"{keyword} keys must be field names (str), got {k!r}")
        if k == "points":
            try:
                v = [[float(a) for a in p] for p in v]
            except (TypeError, ValueError):
                raise TypeError(
                    f"{keyword}['points'] must be pairs of numbers, got {v!r}"
                ) from None
        elif k == "file":
            v = str(v)
        fields[k] = v
    return fields


def _name(keyword: str, value: Any) -> Optional[str]:
    if value is None:
        return None
    if not isinstance(value, str):
        raise TypeError(f"{keyword} must be a name (str), got {type(value).__name__} {value!r}")
    return value


class Vehicle:
    """A quarter car: a preset (default ``car``) with any parameter set over it.

    Parameters (SI units), each keyword-only and optional (the preset's value when not
    given): ``ms`` sprung mass, kg; ``mus`` unsprung mass, kg; ``k1`` spring, N/m; ``k2``
    N/m^2; ``k3`` N/m^3; ``k4`` N/m^4; ``c1`` damper, N s/m; ``c2`` N s^2/m^2; ``c3``
    N s^3/m^3; ``kt1`` tyre, N/m; ``kt2`` N/m^2; ``ct`` tyre damping, N s/m.

    ``model`` is ``"linear"`` or ``"nonlinear"`` (default: the preset's), ``form`` the
    form of the even powers (``"literal"`` or ``"sign-preserving"``), ``tyre``
    ``"bilateral"`` (default) or ``"unilateral"`` (the wheel may leave the road).

    ``spring``, ``damper``, ``bump_stop``, ``rebound_stop`` and ``friction`` make the
    suspension a strut of real elements: each a dict of the fields a scenario file's
    ``[vehicle.damper]`` (and so on) table takes, e.g.
    ``damper={"type": "digressive", "bump_low": 1100.0, ...}`` or
    ``bump_stop={"gap": 0.05, "points": [[0, 0], [0.01, 400], [0.02, 1800]]}``.

    Values are checked by qcar when the vehicle is made: a bad one raises
    :class:`qcar.InvalidArgument` (a ``ValueError``) naming the keyword, the value and
    what is allowed; an unknown keyword raises ``TypeError``.

    >>> car = Vehicle.preset("car-nl", k1=25000.0)
    >>> car.parameters["k1"]
    25000.0
    """

    __slots__ = ("_preset", "_model", "_form", "_tyre", "_set", "_elements", "_resolved", "_given")

    def __init__(
        self,
        *,
        preset: str = "car",
        model: Optional[str] = None,
        form: Optional[str] = None,
        tyre: Optional[str] = None,
        ms: Optional[float] = None,
        mus: Optional[float] = None,
        k1: Optional[float] = None,
        k2: Optional[float] = None,
        k3: Optional[float] = None,
        k4: Optional[float] = None,
        c1: Optional[float] = None,
        c2: Optional[float] = None,
        c3: Optional[float] = None,
        kt1: Optional[float] = None,
        kt2: Optional[float] = None,
        ct: Optional[float] = None,
        spring: Optional[Dict[str, Any]] = None,
        damper: Optional[Dict[str, Any]] = None,
        bump_stop: Optional[Dict[str, Any]] = None,
        rebound_stop: Optional[Dict[str, Any]] = None,
        friction: Optional[Dict[str, Any]] = None,
    ) -> None:
        given = dict(
            ms=ms,
            mus=mus,
            k1=k1,
            k2=k2,
            k3=k3,
            k4=k4,
            c1=c1,
            c2=c2,
            c3=c3,
            kt1=kt1,
            kt2=kt2,
            ct=ct,
        )
        self._preset = _name("preset", preset)
        self._model = _name("model", model)
        self._form = _name("form", form)
        self._tyre = _name("tyre", tyre)
        self._set = [(k, _number(k, v)) for k, v in given.items() if v is not None]
        elements = dict(
            spring=spring,
            damper=damper,
            bump_stop=bump_stop,
            rebound_stop=rebound_stop,
            friction=friction,
        )
        self._elements = [(k, e) for k, v in elements.items() if (e := _element(k, v)) is not None]
        self._resolve()

    def _resolve(self) -> None:
        # Kept: a vehicle does not change, and each run hands these to the engine.
        self._given = {
            "preset": self._preset,
            "model": self._model,
            "form": self._form,
            "tyre": self._tyre,
            "set": self._set,
            "elements": [(k, json.dumps(v)) for k, v in self._elements],
        }
        self._resolved: Dict[str, Any] = _qcar.resolve_vehicle(self._given)

    @classmethod
    def preset(cls, name: str, **parameters: Any) -> Vehicle:
        """The preset ``name`` (``car``, ``bus``, ``car-nl``, ``bus-nl``; see
        :func:`qcar.presets`) with the keyword arguments of :class:`Vehicle` over it."""
        return cls(preset=name, **parameters)

    def replace(self, **changes: Any) -> Vehicle:
        """A copy with some keywords changed (as :class:`Vehicle` takes them)."""
        kw: Dict[str, Any] = dict(
            preset=self._preset, model=self._model, form=self._form, tyre=self._tyre
        )
        kw.update(dict(self._set))
        kw.update(dict(self._elements))
        kw.update(changes)
        return Vehicle(**kw)

    def _args(self) -> Dict[str, Any]:
        return self._given

    @property
    def parameters(self) -> Dict[str, float]:
        """Every parameter's value as resolved (the preset's, with those given), SI."""
        return dict(self._resolved["car"])

    @property
    def model(self) -> str:
        """``linear`` or ``nonlinear``."""
        return str(self._resolved["kind"])

    @property
    def tyre(self) -> str:
        """``bilateral`` or ``unilateral``."""
        return str(self._resolved["tyre"])

    @property
    def form(self) -> str:
        """Form of the non-linear laws' even powers."""
        return str(self._resolved["form"])

    @property
    def preset_name(self) -> str:
        """The preset this vehicle starts from."""
        return str(self._preset)

    @property
    def elements(self) -> Dict[str, Dict[str, Any]]:
        """The strut's element tables given (``damper``, ``bump_stop``, ...), by name."""
        return {k: dict(v) for k, v in self._elements}

    def __getstate__(self) -> Dict[str, Any]:
        return dict(self._given)

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self._preset, self._model = state["preset"], state["model"]
        self._form, self._tyre = state["form"], state["tyre"]
        self._set = [tuple(x) for x in state["set"]]
        self._elements = [(k, json.loads(v)) for k, v in state.get("elements", [])]
        self._resolve()

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Vehicle)
            and self._resolved == other._resolved
            and self._elements == other._elements
        )

    def __hash__(self) -> int:
        return hash(repr(self))

    def __repr__(self) -> str:
        parts = [f"preset={self._preset!r}"]
        for k in ("model", "form", "tyre"):
            v = getattr(self, "_" + k)
            if v is not None:
                parts.append(f"{k}={v!r}")
        parts += [f"{k}={v!r}" for k, v in self._set]
        parts += [f"{k}={v!r}" for k, v in self._elements]
        return f"Vehicle({', '.join(parts)})"


def presets() -> List[Dict[str, Any]]:
    """The built-in vehicles: for each its ``name``, ``description``, default
    ``model`` and every parameter's value (SI units, see :data:`PARAMETERS`)."""
    return _qcar.presets()
