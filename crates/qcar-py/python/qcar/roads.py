"""Roads: one class per kind of qcar's registry of road kinds.

Every keyword is optional and takes the library's default when not given (see each
class); values are checked by qcar when the road is made, and a bad one raises
:class:`qcar.InvalidArgument` naming the field (``road.amplitude``), the value and what
is allowed. ``qcar.road("sine:amplitude=0.15,omega=30")`` reads the one-line form of the
program's ``--road``.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from typing import Any, Dict, Optional

import numpy as np

from . import _qcar
from .vehicle import _name, _number

__all__ = [
    "Road",
    "Sine",
    "Step",
    "Bump",
    "Pothole",
    "Ramp",
    "Chirp",
    "Iso8608",
    "Profile",
    "road",
]


class Road:
    """A road: its kind (``type``) and the fields given, as a scenario file's
    ``[road]`` table holds them."""

    kind: str = ""
    __slots__ = ("_fields", "_description", "_given")

    def __init__(
        self,
        numbers: Optional[Dict[str, Any]] = None,
        names: Optional[Dict[str, Any]] = None,
        **fields: Any,
    ) -> None:
        # Numbers and names are checked for their Python type here, their values by qcar.
        fields.update({k: None if v is None else _number(k, v) for k, v in (numbers or {}).items()})
        fields.update({k: _name(k, v) for k, v in (names or {}).items()})
        self._fields = {k: v for k, v in fields.items() if v is not None}
        self._check()

    def _check(self) -> None:
        # Kept: a road does not change, and each run hands its table to the engine.
        self._given = {"type": self.kind, **self._fields}
        self._description = _qcar.check_road(self._given)

    def _table(self) -> Dict[str, Any]:
        return self._given

    @property
    def fields(self) -> Dict[str, Any]:
        """The fields given (library names, SI units); the others take their defaults."""
        return dict(self._fields)

    def describe(self) -> str:
        """One line, as the program's outputs describe the road."""
        return self._description

    def __getstate__(self) -> Dict[str, Any]:
        return dict(self._fields)

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self._fields = state
        self._check()

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other._fields == self._fields  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash(repr(self))

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self._fields.items())
        return f"{type(self).__name__}({args})"


class Sine(Road):
    """``A sin(w t)``: ``amplitude`` A, m (default 0.15); ``omega`` w, rad/s (default 30
    unless ``speed`` and ``wavelength`` are given); or ``speed`` v, m/s, with
    ``wavelength``, m (w = 2 pi v / wavelength)."""

    kind = "sine"
    __slots__ = ()

    def __init__(
        self,
        *,
        amplitude: Optional[float] = None,
        omega: Optional[float] = None,
        speed: Optional[float] = None,
        wavelength: Optional[float] = None,
    ) -> None:
        super().__init__(dict(amplitude=amplitude, omega=omega, speed=speed, wavelength=wavelength))


class Step(Road):
    """A step of ``height`` h, m (default 0.15) at ``time`` t0, s (default 1)."""

    kind = "step"
    __slots__ = ()

    def __init__(self, *, height: Optional[float] = None, time: Optional[float] = None) -> None:
        super().__init__(dict(height=height, time=time))


class Bump(Road):
    """A single bump crossed at a speed: ``height``, m (default 0.05); ``length`` along
    the road, m (0.5); ``speed``, m/s (5); placed by ``distance`` travelled before it, m,
    or by ``time``, s (default 0.5 s); ``shape`` ``"cosine"`` (default) or
    ``"half-sine"``."""

    kind = "bump"
    __slots__ = ()

    def __init__(
        self,
        *,
        height: Optional[float] = None,
        length: Optional[float] = None,
        speed: Optional[float] = None,
        distance: Optional[float] = None,
        time: Optional[float] = None,
        shape: Optional[str] = None,
    ) -> None:
        super().__init__(
            dict(height=height, length=length, speed=speed, distance=distance, time=time),
            dict(shape=shape),
        )


class Pothole(Road):
    """A pothole, a bump's negative: ``depth``, m (default 0.05); ``length``, m (0.5);
    ``speed``, m/s (5); ``distance``, m, or ``time``, s (0.5); ``shape`` ``"cosine"``
    or ``"half-sine"``."""

    kind = "pothole"
    __slots__ = ()

    def __init__(
        self,
        *,
        depth: Optional[float] = None,
        length: Optional[float] = None,
        speed: Optional[float] = None,
        distance: Optional[float] = None,
        time: Optional[float] = None,
        shape: Optional[str] = None,
    ) -> None:
        super().__init__(
            dict(depth=depth, length=length, speed=speed, distance=distance, time=time),
            dict(shape=shape),
        )


class Ramp(Road):
    """A linear ramp to a new level: ``height`` change, m (default 0.1; negative for a
    descent); ``length``, m (2); ``speed``, m/s (5); ``distance``, m, or ``time``, s
    (0.5)."""

    kind = "ramp"
    __slots__ = ()

    def __init__(
        self,
        *,
        height: Optional[float] = None,
        length: Optional[float] = None,
        speed: Optional[float] = None,
        distance: Optional[float] = None,
        time: Optional[float] = None,
    ) -> None:
        super().__init__(
            dict(height=height, length=length, speed=speed, distance=distance, time=time)
        )


class Chirp(Road):
    """A sine sweep: ``amplitude``, m (default 0.01); from ``f_start``, Hz (0.5) to
    ``f_end``, Hz (20) over ``sweep_time``, s (20), then at f_end; ``sweep`` law
    ``"linear"`` (default) or ``"exponential"``."""

    kind = "chirp"
    __slots__ = ()

    def __init__(
        self,
        *,
        amplitude: Optional[float] = None,
        f_start: Optional[float] = None,
        f_end: Optional[float] = None,
        sweep_time: Optional[float] = None,
        sweep: Optional[str] = None,
    ) -> None:
        super().__init__(
            dict(amplitude=amplitude, f_start=f_start, f_end=f_end, sweep_time=sweep_time),
            dict(sweep=sweep),
        )


class Iso8608(Road):
    """An ISO 8608 random road: ``road_class`` ``"A"`` (best) to ``"H"`` (default
    ``"C"``); ``seed`` of the random phases (int >= 0, default 1); ``speed``, m/s (20);
    ``length`` of the synthesised profile, m (250, then it repeats); ``n_min`` and
    ``n_max``, the band synthesised, cycles/m (0.01 to 10); ``fade_in``, m (5)."""

    kind = "iso8608"
    __slots__ = ()

    def __init__(
        self,
        *,
        road_class: Optional[str] = None,
        seed: Optional[int] = None,
        speed: Optional[float] = None,
        length: Optional[float] = None,
        n_min: Optional[float] = None,
        n_max: Optional[float] = None,
        fade_in: Optional[float] = None,
    ) -> None:
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))):
            raise TypeError(
                f"seed must be a whole number (int), got {type(seed).__name__} {seed!r}"
            )
        # `class` is the field's name in files and sweeps; a keyword cannot be called so.
        super().__init__(
            dict(speed=speed, length=length, n_min=n_min, n_max=n_max, fade_in=fade_in),
            {"class": _name("road_class", road_class)},
            seed=None if seed is None else int(seed),
        )


_PROFILE_DIR: Optional[str] = None


def _profile_file(distance: np.ndarray, elevation: np.ndarray) -> str:
    """The points as the CSV file a profile road reads, written once per process into
    a folder removed at exit (each number in its shortest exact form)."""
    global _PROFILE_DIR
    if _PROFILE_DIR is None:
        _PROFILE_DIR = tempfile.mkdtemp(prefix="qcar-profiles-")
        atexit.register(shutil.rmtree, _PROFILE_DIR, True)
    fd, path = tempfile.mkstemp(suffix=".csv", dir=_PROFILE_DIR)
    with os.fdopen(fd, "w") as f:
        f.write("".join(f"{x!r},{y!r}\n" for x, y in zip(distance.tolist(), elevation.tolist())))
    return path


class Profile(Road):
    """A measured profile crossed at ``speed``, m/s (default 10): ``distance``, m
    (strictly increasing) and ``elevation``, m, as 1-D arrays of the same length (at
    least two points). The road is the profile relative to its first elevation."""

    kind = "profile"
    __slots__ = ("distance", "elevation")

    def __init__(self, distance: Any, elevation: Any, *, speed: Optional[float] = None) -> None:
        d = np.ascontiguousarray(distance, dtype=np.float64)
        e = np.ascontiguousarray(elevation, dtype=np.float64)
        for name, a in (("distance", d), ("elevation", e)):
            if a.ndim != 1:
                raise ValueError(f"invalid {name}: expected a 1-D array, got shape {a.shape}")
        if d.shape != e.shape:
            raise ValueError(
                f"invalid elevation: expected as many points as distance ({d.size}), got {e.size}"
            )
        self.distance, self.elevation = d, e
        path = _profile_file(d, e)
        try:
            super().__init__(dict(speed=speed), file=path)
        except ValueError as err:
            # The library names a point by its line in the file, the point's number.
            message = str(err).replace(f"{path}:", "point ")
            raise ValueError(f"invalid Profile points (counted from 1): {message}") from None

    def __getstate__(self) -> Dict[str, Any]:  # type: ignore[override]
        return {
            "distance": self.distance,
            "elevation": self.elevation,
            "speed": self._fields.get("speed"),
        }

    def __setstate__(self, state: Dict[str, Any]) -> None:  # type: ignore[override]
        self.__init__(state["distance"], state["elevation"], speed=state["speed"])  # type: ignore[misc]

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Profile)
            and np.array_equal(self.distance, other.distance)
            and np.array_equal(self.elevation, other.elevation)
            and self._fields.get("speed") == other._fields.get("speed")
        )

    __hash__ = Road.__hash__

    def __repr__(self) -> str:
        return f"Profile(<{self.distance.size} points>, speed={self._fields.get('speed')!r})"


_KINDS = {c.kind: c for c in (Sine, Step, Bump, Pothole, Ramp, Chirp, Iso8608)}


def road(text: str) -> Road:
    """The road of the program's one-line form, e.g. ``"sine:amplitude=0.15,omega=30"``,
    ``"iso8608:class=C,speed=20,seed=1"`` or ``"profile:file=road.csv,speed=10"``."""
    if not isinstance(text, str):
        raise TypeError(f"road must be text (str), got {type(text).__name__}")
    fields = _qcar.parse_road(text)
    kind = fields.pop("type")
    if kind == "profile":
        r = Road.__new__(_FileProfile)
        Road.__init__(r, **fields)
        return r
    cls = _KINDS[kind]
    r = cls.__new__(cls)
    Road.__init__(r, **fields)
    return r


class _FileProfile(Road):
    """A measured profile read from its CSV file (``qcar.road("profile:file=...")``)."""

    kind = "profile"
    __slots__ = ()
