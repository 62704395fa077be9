"""Every bad argument raises ValueError or TypeError naming it; nothing panics."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
import qcar
from qcar import roads

INVALID = [
    # (call, the keyword named, words of what is allowed)
    (lambda: qcar.Vehicle(ms=-1.0), "ms", "> 0"),
    (lambda: qcar.Vehicle(c1=math.inf), "c1", "finite"),
    (lambda: qcar.Vehicle(kt1=math.nan), "kt1", "finite"),
    (lambda: qcar.Vehicle.preset("truck"), "preset", "car, bus, car-nl, bus-nl"),
    (lambda: qcar.Vehicle(model="quadratic"), "model", "linear, nonlinear"),
    (lambda: qcar.Vehicle(form="odd"), "form", "literal, sign-preserving"),
    (lambda: qcar.Vehicle(tyre="sticky"), "tyre", "bilateral, unilateral"),
    (lambda: roads.Sine(amplitude=math.nan), "road.amplitude", "finite"),
    (lambda: roads.Step(time=-1.0), "road.time", ">= 0"),
    (lambda: roads.Bump(height=0.0), "road.height", "> 0"),
    (lambda: roads.Pothole(length=-2.0), "road.length", "> 0"),
    (lambda: roads.Ramp(height=0.0), "road.height", "non-zero"),
    (lambda: roads.Chirp(f_start=0.0), "road.f_start", "> 0"),
    (lambda: roads.Iso8608(speed=-20.0), "road.speed", "> 0"),
    (lambda: roads.Iso8608(n_min=5.0, n_max=1.0), "road.n_max", "n_min"),
    (lambda: qcar.run(solver="euler"), "solver", "rk4, dopri5, exact"),
    (lambda: qcar.run(step=0.0), "step", "> 0"),
    (lambda: qcar.run(step=10.0), "step", "duration"),
    (lambda: qcar.run(duration=math.inf), "duration", "finite"),
    (lambda: qcar.run(output_step=0.0075), "output_step", "multiple"),
    (lambda: qcar.run(rtol=1e-8), "rtol", "dopri5"),
    (lambda: qcar.run(solver="dopri5", step=0.001), "step", "dopri5"),
    (lambda: qcar.run(solver="dopri5", rtol=1.0), "rtol", "tolerance"),
    (lambda: qcar.run("car-nl", solver="exact"), "solver", "linear"),
    (lambda: qcar.sweep(grid={"c1": [-1.0, 500.0]}), "grid['c1']", ">= 0"),
    (lambda: qcar.sweep(grid={"mass": [1.0]}), "grid", "ms, mus"),
    (lambda: qcar.sweep(grid={"c1": []}), "grid['c1']", "at least one value"),
    (lambda: qcar.sweep(grid={"road.seed": [1]}), "grid['road.seed']", "iso8608"),
    (lambda: qcar.sweep(grid={"c1": ["soft"]}), "grid['c1']", "number"),
    (lambda: qcar.sweep(sample="lhs", n=0, ranges={"c1": (1.0, 2.0)}), "n", "at least 1"),
    (lambda: qcar.sweep(sample="lhs", ranges={"c1": (1.0, 2.0)}), "n", "number"),
    (lambda: qcar.sweep(sample="sobol", n=4, ranges={"c1": (1.0, 2.0)}), "sample", "lhs"),
    (lambda: qcar.sweep(sample="lhs", n=4, ranges={"c1": (2.0, 1.0)}), "ranges['c1']", "low"),
    (lambda: qcar.sweep(grid={"c1": [1.0]}, sample="lhs"), "grid", "not both"),
    (lambda: qcar.sweep(), "grid", "a design"),
    (lambda: qcar.sweep(grid={"c1": [1e3]}, metrics=["comfort"]), "metrics", "aw"),
    (lambda: qcar.sweep(grid={"c1": [1e3]}, solver="dopri5"), "solver", "fixed step"),
    (lambda: qcar.sweep(grid={"c1": [1e3]}, threads=0), "threads", "1 to"),
    (lambda: qcar.frf(frequencies=[1.0, -2.0]), "frequencies", "> 0"),
]


@pytest.mark.parametrize("call, field, allowed", INVALID)
def test_invalid_values_name_the_keyword_the_value_and_what_is_allowed(call, field, allowed):
    with pytest.raises(qcar.InvalidArgument) as e:
        call()
    err = e.value
    assert isinstance(err, ValueError)
    assert err.field == field, str(err)
    assert allowed in err.allowed, str(err)
    assert str(err).startswith(f"invalid {field} = {err.value}: expected ")
    # Worded for Python: no program flag, no file table.
    assert "--" not in str(err) and "vehicle." not in str(err) and "solver." not in str(err)


WRONG_TYPE = [
    lambda: qcar.Vehicle(ms="heavy"),
    lambda: qcar.Vehicle(k1=True),
    lambda: qcar.Vehicle(mass=300.0),
    lambda: qcar.Vehicle("car"),
    lambda: qcar.Vehicle(preset=3),
    lambda: roads.Sine(amplitude="big"),
    lambda: roads.Sine(frequency=3.0),
    lambda: roads.Sine(0.1),
    lambda: roads.Iso8608(seed=1.5),
    lambda: roads.Iso8608(road_class=3),
    lambda: qcar.road(3),
    lambda: qcar.run(qcar.roads.Sine()),
    lambda: qcar.run(road=3.0),
    lambda: qcar.run(step="fine"),
    lambda: qcar.run(solver=4),
    lambda: qcar.run(method="rk4"),
    lambda: qcar.sweep(grid=[("c1", [1.0])]),
    lambda: qcar.sweep(grid={"c1": 5.0}),
    lambda: qcar.sweep(grid={"c1": [True]}),
    lambda: qcar.sweep(sample="lhs", n=2.5, ranges={"c1": (1.0, 2.0)}),
    lambda: qcar.sweep(sample="lhs", n=4, ranges={"c1": 5}),
    lambda: qcar.sweep(grid={"c1": [1e3]}, speed=3),
    lambda: qcar.frf(weighted="yes"),
    lambda: qcar.study(out=3),
]


@pytest.mark.parametrize("call", WRONG_TYPE)
def test_wrong_types_and_unknown_keywords_raise_type_error(call):
    with pytest.raises(TypeError):
        call()


def test_other_refusals_are_value_errors():
    with pytest.raises(ValueError, match="road"):
        qcar.road("hill:height=1")
    with pytest.raises(ValueError, match="strictly increase"):
        roads.Profile([0.0, 1.0, 1.0], [0.0, 0.1, 0.2])
    with pytest.raises(ValueError, match="as many points"):
        roads.Profile([0.0, 1.0], [0.0])
    with pytest.raises(ValueError, match="output"):
        qcar.sweep(grid={"c1": [1e3]}, output="excel")


def test_random_inputs_never_panic():
    """Extreme and random values give qcar's exceptions, never a PanicException."""
    rng = random.Random(1)
    extremes = [0.0, -0.0, 1e-300, 1e300, -1e300, math.inf, -math.inf, math.nan, 5e-324, 1.0]
    names = [p[0] for p in qcar.PARAMETERS]
    for _ in range(300):
        kw = {rng.choice(names): rng.choice(extremes) for _ in range(rng.randint(1, 3))}
        road = rng.choice(
            [
                lambda: roads.Sine(amplitude=rng.choice(extremes), omega=rng.choice(extremes)),
                lambda: roads.Iso8608(length=rng.choice(extremes), speed=rng.choice(extremes)),
                lambda: roads.Bump(height=rng.choice(extremes), speed=rng.choice(extremes)),
                lambda: roads.Chirp(f_end=rng.choice(extremes), sweep_time=rng.choice(extremes)),
            ]
        )
        try:
            r = qcar.run(
                qcar.Vehicle(**kw),
                road(),
                duration=rng.choice([0.05, 1e-9, 2.0]),
                step=rng.choice([None, 1e-4, 0.01, 1e-300]),
            )
            assert all(np.isfinite(r[s[0]]).all() for s in qcar.SIGNALS)
            assert isinstance(r.metrics, dict)
        except (ValueError, TypeError, qcar.DivergenceError):
            pass
        try:
            qcar.sweep(
                qcar.Vehicle(**kw) if rng.random() < 0.3 else None,
                grid={rng.choice(names): [rng.choice(extremes)]},
                duration=0.1,
                metrics=["aw", "peak_a1"],
            )
        except (ValueError, TypeError):
            pass


def test_exceptions_survive_pickling():
    import pickle

    with pytest.raises(qcar.InvalidArgument) as e:
        qcar.Vehicle(ms=-3.0)
    again = pickle.loads(pickle.dumps(e.value))
    assert (again.field, again.value, str(again)) == ("ms", "-3", str(e.value))
    with pytest.raises(qcar.DivergenceError) as d:
        qcar.run(qcar.Vehicle(kt1=1e9), roads.Step())
    again = pickle.loads(pickle.dumps(d.value))
    assert (again.t, again.state) == (d.value.t, d.value.state)
