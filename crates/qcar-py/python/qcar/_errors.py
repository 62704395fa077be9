"""qcar's exceptions: an invalid argument names its keyword, value and what is allowed."""

from __future__ import annotations

from typing import List


class InvalidArgument(ValueError):
    """A value qcar refuses.

    Attributes:
        field: the keyword (or keyword and key, ``grid['c1']``) that held it.
        value: the value, as given.
        allowed: what would have been accepted.
    """

    def __init__(self, message: str, field: str, value: str, allowed: str) -> None:
        super().__init__(message)
        self.field = field
        self.value = value
        self.allowed = allowed

    def __reduce__(self) -> tuple:
        # Picklable (a Dask worker's error reaches the client whole).
        return (type(self), (str(self), self.field, self.value, self.allowed))


class DivergenceError(RuntimeError):
    """A simulation whose state became non-finite or physically absurd.

    Attributes:
        t: time of the first bad state, s.
        state: the state ``[x1, v1, x2, v2]`` there (m, m/s, m, m/s).
        bound: the bound that was exceeded (m or m/s; NaN when not known).
    """

    def __init__(self, message: str, t: float, state: List[float], bound: float) -> None:
        super().__init__(message)
        self.t = t
        self.state = list(state)
        self.bound = bound

    def __reduce__(self) -> tuple:
        return (type(self), (str(self), self.t, self.state, self.bound))


# Shown as qcar.InvalidArgument and qcar.DivergenceError in tracebacks.
InvalidArgument.__module__ = "qcar"
DivergenceError.__module__ = "qcar"
