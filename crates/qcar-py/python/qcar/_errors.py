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
