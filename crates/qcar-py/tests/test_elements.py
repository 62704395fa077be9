"""A vehicle with real elements (tables, a digressive damper, stops, friction): the
program's numbers from Python, strict input, and sweeps of their scales and gaps."""

from __future__ import annotations

import json
import pickle

import pytest
import qcar
from conftest import read_csv_exact
from qcar import roads

DAMPER = {
    "type": "digressive",
    "bump_low": 1100.0,
    "bump_high": 500.0,
    "bump_knee": 0.12,
    "rebound_low": 2600.0,
    "rebound_high": 1200.0,
    "rebound_knee": 0.15,
}
BUMP_STOP = {"gap": 0.03, "points": [[0, 0], [0.01, 400], [0.02, 1800], [0.03, 7000]]}
FRICTION = {"force": 40.0, "velocity_scale": 0.01}

SCENARIO = """
duration = 2.0
[vehicle]
preset = "car"
[vehicle.damper]
type = "digressive"
bump_low = 1100.0
bump_high = 500.0
bump_knee = 0.12
rebound_low = 2600.0
rebound_high = 1200.0
rebound_knee = 0.15
[vehicle.bump_stop]
gap = 0.03
points = [[0, 0], [0.01, 400], [0.02, 1800], [0.03, 7000]]
[vehicle.friction]
force = 40.0
velocity_scale = 0.01
[road]
type = "bump"
height = 0.1
speed = 8.0
"""


def strut_car() -> qcar.Vehicle:
    return qcar.Vehicle(damper=DAMPER, bump_stop=BUMP_STOP, friction=FRICTION)


def test_a_strut_in_python_gives_the_programs_summary(cli, tmp_path):
    scenario = tmp_path / "strut.toml"
    scenario.write_text(SCENARIO)
    out = tmp_path / "run.json"
    cli("run", "-c", str(scenario), "--json", str(out), "--quiet")
    expected = json.loads(out.read_text())
    r = qcar.run(strut_car(), roads.Bump(height=0.1, speed=8.0), duration=2.0)
    got = r.summary()
    got["metrics"] = r.metrics
    assert got == expected
    stops = got["elements"]["stops"]
    assert stops[0]["side"] == "bump" and stops[0]["engagements"] >= 1
    assert stops[0]["peak_force"] > 0 and stops[0]["contact_time"] > 0


def test_the_elements_survive_pickling_and_replace():
    car = strut_car()
    again = pickle.loads(pickle.dumps(car))
    assert again == car and again.elements["damper"] == DAMPER
    softer = car.replace(friction={"force": 10.0})
    assert softer.elements["friction"] == {"force": 10.0}
    assert softer != car


def test_modes_see_the_strut_linearised_about_rest():
    strut = qcar.modes(qcar.Vehicle(damper=DAMPER, bump_stop=BUMP_STOP))
    # The same spring (the stop is clear at rest), and the damping at rest is the mean
    # of the digressive damper's low-speed slopes: (1100 + 2600) / 2 = 1850 N s/m.
    assert strut == qcar.modes(qcar.Vehicle(c1=1850.0))
    # Friction adds its slope at rest, F0 / v0.
    rubbing = qcar.modes(strut_car())
    assert rubbing == qcar.modes(qcar.Vehicle(c1=1850.0 + 40.0 / 0.01))


@pytest.mark.parametrize(
    "element, fields, match",
    [
        ("damper", {"type": "digressive", "bump_lo": 1.0}, "unknown field `bump_lo`"),
        ("damper", {"type": "spline"}, "damper.type = spline"),
        ("bump_stop", {"gap": -0.01, "k1": 1e5}, "bump_stop.gap = -0.01"),
        ("bump_stop", {"gap": 0.02, "points": [[0, 0], [0.01]]}, r"bump_stop.points\[1\]"),
        ("damper", {"points": [[0, 0], [-1, 5]]}, r"damper.points\[1\] = -1"),
        ("friction", {"force": 10.0, "gap": 0.1}, "friction.gap"),
    ],
)
def test_bad_elements_name_the_field_and_the_value(element, fields, match):
    with pytest.raises(ValueError, match=match):
        qcar.Vehicle(**{element: fields})


def test_a_strut_sweeps_as_the_program_sweeps_it(cli, tmp_path):
    base = tmp_path / "strut.toml"
    base.write_text(SCENARIO.split("[road]")[0] + '[road]\ntype = "sine"\n')
    out = tmp_path / "sweep.csv"
    grid = ["--grid", "damper.scale=0.8,1.25", "--grid", "bump_stop.gap=0.01,0.03"]
    metrics = "peak_a1,peak_travel,rms_tyre_load"
    cli("sweep", "--base", str(base), *grid, "--metrics", metrics, "-o", str(out), "--quiet")
    expected = read_csv_exact(out)
    got = qcar.sweep(
        strut_car(),
        roads.Sine(),
        grid={"damper.scale": [0.8, 1.25], "bump_stop.gap": [0.01, 0.03]},
        metrics=metrics.split(","),
        duration=2.0,
    )
    assert list(got.columns) == list(expected.columns)
    for c in got.columns:
        assert got[c].astype(str).tolist() == expected[c].astype(str).tolist(), c
    assert (got["status"] == "ok").all()
    # The gap moves the stop: the near one changes the response.
    near, far = got[got["bump_stop.gap"] == 0.01], got[got["bump_stop.gap"] == 0.03]
    assert (near["peak_a1"].to_numpy() != far["peak_a1"].to_numpy()).all()
