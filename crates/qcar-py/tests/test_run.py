"""`qcar.run` gives the program's numbers, and the linear car agrees with SciPy."""

from __future__ import annotations

import json

import numpy as np
import pytest
import qcar
from conftest import read_csv_exact
from qcar import roads

CASES = [
    # (program flags, Python call)
    ([], lambda: qcar.run()),
    (
        ["--preset", "car-nl", "--road", "step", "--set", "k1=25000"],
        lambda: qcar.run(qcar.Vehicle.preset("car-nl", k1=25000.0), roads.Step()),
    ),
    (
        [
            "--preset",
            "bus",
            "--road",
            "sine:speed=9.5,wavelength=2",
            "--solver",
            "dopri5",
            "--rtol",
            "1e-9",
        ],
        lambda: qcar.run("bus", roads.Sine(speed=9.5, wavelength=2.0), solver="dopri5", rtol=1e-9),
    ),
    (
        ["--road", "bump:height=0.1,speed=10", "--tyre", "unilateral", "--duration", "3"],
        lambda: qcar.run(None, roads.Bump(height=0.1, speed=10.0), tyre="unilateral", duration=3.0),
    ),
    (
        ["--road", "iso8608:class=D,speed=25,seed=7", "--duration", "4", "--step", "0.002"],
        lambda: qcar.run(
            None, qcar.road("iso8608:class=D,speed=25,seed=7"), duration=4, step=0.002
        ),
    ),
    (
        [
            "--preset",
            "car",
            "--solver",
            "exact",
            "--road",
            "chirp:f_end=10",
            "--output-step",
            "0.01",
        ],
        lambda: qcar.run("car", roads.Chirp(f_end=10.0), solver="exact", output_step=0.01),
    ),
]


@pytest.mark.parametrize("args, call", CASES)
def test_run_gives_the_programs_summary_and_metrics(cli, tmp_path, args, call):
    out = tmp_path / "run.json"
    cli("run", *args, "--json", str(out), "--quiet")
    expected = json.loads(out.read_text())
    r = call()
    got = r.summary()
    got["metrics"] = r.metrics
    assert got == expected


def test_signals_are_read_only_views_with_units():
    r = qcar.run()
    a, b = r.sprung_displacement, r["x1"]
    assert np.shares_memory(a, b)
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0] = 1.0
    assert r.t.shape == a.shape == (1001,)
    assert r.t[-1] == 5.0
    assert r.units["sprung_acceleration"] == "m/s^2"
    assert r.units["t"] == "s"
    summary = {s["signal"]: s for s in r.summary()["signals"]}
    assert summary["sprung_acceleration"]["peak"] == np.abs(r.sprung_acceleration).max()
    with pytest.raises(qcar.InvalidArgument, match="signal"):
        r["x9"]


def test_to_pandas_names_units_and_matches_the_arrays():
    df = qcar.run(duration=1.0).to_pandas()
    assert df.index.name == "time [s]"
    assert "sprung_acceleration [m/s^2]" in df.columns
    assert df.attrs["units"]["tyre_force"] == "N"
    r = qcar.run(duration=1.0)
    np.testing.assert_array_equal(df["tyre_force [N]"].to_numpy(), r.tyre_force)


def test_plot_draws_one_panel_per_unit():
    import matplotlib

    matplotlib.use("Agg")
    fig = qcar.run(duration=1.0).plot()
    assert len(fig.axes) == 3  # m (road, displacements, travel), m/s^2, N
    labels = [line.get_label() for ax in fig.axes for line in ax.lines]
    assert "sprung_displacement" in labels and "tyre_force" in labels


def test_the_linear_car_agrees_with_scipy():
    from scipy.integrate import solve_ivp

    car = qcar.Vehicle.preset("car")
    p = car.parameters
    a, w = 0.15, 30.0
    r = qcar.run(
        car,
        roads.Sine(amplitude=a, omega=w),
        solver="dopri5",
        rtol=1e-11,
        atol=1e-14,
        output_step=0.01,
    )

    def rhs(t, y):
        x1, v1, x2, v2 = y
        road, road_rate = a * np.sin(w * t), a * w * np.cos(w * t)
        fs = p["k1"] * (x1 - x2) + p["c1"] * (v1 - v2)
        ft = p["kt1"] * (x2 - road) + p["ct"] * (v2 - road_rate)
        return [v1, -fs / p["ms"], v2, (fs - ft) / p["mus"]]

    ref = solve_ivp(rhs, (0, 5), [0, 0, 0, 0], method="DOP853", t_eval=r.t, rtol=1e-12, atol=1e-14)
    assert ref.success
    np.testing.assert_allclose(r.sprung_displacement, ref.y[0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.unsprung_displacement, ref.y[2], rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.suspension_travel, ref.y[0] - ref.y[2], rtol=0, atol=1e-9)
    # RK4 at the study's step is close but not equal: the comparison can fail.
    rk4 = qcar.run(car, roads.Sine(amplitude=a, omega=w), output_step=0.01)
    assert np.abs(rk4.sprung_displacement - ref.y[0]).max() > 1e-7


def test_the_exact_propagator_agrees_with_the_matrix_exponential():
    from scipy.linalg import expm

    car = qcar.Vehicle.preset("car")
    p = car.parameters
    h, height = 0.01, 0.1
    r = qcar.run(car, roads.Step(height=height, time=0.0), solver="exact", step=h, duration=2.0)
    m = np.array(
        [
            [0, 1, 0, 0],
            [-p["k1"] / p["ms"], -p["c1"] / p["ms"], p["k1"] / p["ms"], p["c1"] / p["ms"]],
            [0, 0, 0, 1],
            [
                p["k1"] / p["mus"],
                p["c1"] / p["mus"],
                -(p["k1"] + p["kt1"]) / p["mus"],
                -p["c1"] / p["mus"],
            ],
        ]
    )
    b = np.array([0, 0, 0, p["kt1"] / p["mus"]]) * height
    # With the road constant at `height` after t = 0 the state tends to [h, 0, h, 0].
    eq = np.array([height, 0, height, 0])
    phi = expm(m * h)
    y = np.zeros(4)
    xs = [y[0]]
    for _ in range(len(r) - 1):
        y = eq + phi @ (y - eq)
        xs.append(y[0])
    assert np.allclose(m @ eq + b, 0)
    np.testing.assert_allclose(r.sprung_displacement, xs, rtol=0, atol=1e-12)


def test_modes_and_frf_are_the_programs(cli, tmp_path):
    modes = qcar.modes(qcar.Vehicle.preset("bus"))
    assert [m["name"] for m in modes] == ["body bounce", "wheel hop"]
    assert 0 < modes[0]["natural_frequency"] < modes[1]["natural_frequency"]
    out = tmp_path / "frf.csv"
    cli("frf", "--preset", "bus", "--weighted", "--csv", str(out), "--quiet")
    expected = read_csv_exact(out)
    got = qcar.frf(qcar.Vehicle.preset("bus"), weighted=True)
    # The program's frequencies are the default's log-spaced ones: give them as they are.
    f = expected["frequency [Hz]"].to_numpy()
    got = qcar.frf(qcar.Vehicle.preset("bus"), f, weighted=True)
    for col in expected.columns:
        name = col.split(" [")[0]
        np.testing.assert_array_equal(got[name], expected[col].to_numpy(), err_msg=col)
    assert qcar.frf.units["tyre_force"] == "N/m"  # type: ignore[attr-defined]


def test_divergence_raises_with_the_time_and_state():
    with pytest.raises(qcar.DivergenceError) as e:
        qcar.run(qcar.Vehicle(kt1=1e9), roads.Step(), step=0.005)
    err = e.value
    assert isinstance(err, RuntimeError)
    assert 0 < err.t <= 5.0
    assert len(err.state) == 4
    assert "diverged" in str(err)


def test_profile_roads_from_arrays_equal_the_programs_file(cli, tmp_path):
    d = np.linspace(0.0, 50.0, 201)
    e = 0.02 * np.sin(d) + 0.001 * d
    f = tmp_path / "road.csv"
    f.write_text("".join(f"{x!r},{y!r}\n" for x, y in zip(d.tolist(), e.tolist())))
    out = tmp_path / "run.json"
    cli("run", "--road", f"profile:file={f},speed=10", "--json", str(out), "--quiet")
    expected = json.loads(out.read_text())
    r = qcar.run(None, roads.Profile(d, e, speed=10.0))
    got = r.summary()
    got["metrics"] = r.metrics
    expected["road"] = got["road"] = None  # the road's description names its file
    assert got == expected
