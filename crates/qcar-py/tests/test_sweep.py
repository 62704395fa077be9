"""`qcar.sweep` gives the program's rows bit for bit, stops on Ctrl-C, reports progress."""

from __future__ import annotations

import _thread
import threading
import time

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import qcar
from conftest import read_csv_exact
from qcar import roads


def program_rows(cli, tmp_path, args: str):
    out = tmp_path / "sweep.csv"
    cli("sweep", *args.split(), "-o", str(out), "--quiet")
    return read_csv_exact(out)


def same_rows(got: pd.DataFrame, expected: pd.DataFrame):
    assert list(got.columns) == list(expected.columns)
    assert len(got) == len(expected)
    for c in got.columns:
        a, b = got[c], expected[c]
        if isinstance(a.dtype, pd.CategoricalDtype) or a.dtype == object:
            assert a.astype(str).tolist() == b.astype(str).tolist(), c
        else:
            np.testing.assert_array_equal(a.to_numpy(), b.to_numpy(), err_msg=c)


def test_a_grid_gives_the_programs_rows(cli, tmp_path):
    expected = program_rows(
        cli,
        tmp_path,
        "--preset car --road sine:amplitude=0.02,omega=20 --grid c1=500:3000:6 "
        "--grid k1=1e4,2e4,3e4 --metrics "
        "aw,vdv,rms_tyre_load,peak_travel,lift_off",
    )
    got = qcar.sweep(
        "car",
        roads.Sine(amplitude=0.02, omega=20.0),
        grid={"c1": np.linspace(500, 3000, 6), "k1": [1e4, 2e4, 3e4]},
        metrics=["aw", "vdv", "rms_tyre_load", "peak_travel", "lift_off"],
    )
    same_rows(got, expected)
    assert got.attrs["units"] == {
        "c1": "N s/m",
        "k1": "N/m",
        "aw": "m/s^2",
        "vdv": "m/s^1.75",
        "rms_tyre_load": "N",
        "peak_travel": "m",
        "lift_off": "1",
    }


def test_names_seeds_and_a_sample_give_the_programs_rows(cli, tmp_path):
    expected = program_rows(
        cli,
        tmp_path,
        "--road iso8608:speed=20 --grid road.class=A,C,E --grid road.seed=1:3:3 "
        "--grid c1=800,1600 --metrics aw,rms_tyre_load",
    )
    got = qcar.sweep(
        None,
        roads.Iso8608(speed=20.0),
        grid={"road.class": ["A", "C", "E"], "road.seed": [1, 2, 3], "c1": [800, 1600]},
        metrics="aw,rms_tyre_load",
    )
    same_rows(got, expected)
    assert got["road.seed"].dtype == np.int64
    expected = program_rows(
        cli,
        tmp_path,
        "--preset car-nl --road sine:amplitude=0.05 --sample lhs --n 3000 "
        "--seed 1 --range c1=500:3000 --range k1=1e4:4e4 --range "
        "road.omega=5:60",
    )
    got = qcar.sweep(
        "car-nl",
        "sine:amplitude=0.05",
        sample="lhs",
        n=3000,
        seed=1,
        ranges={"c1": (500, 3000), "k1": (1e4, 4e4), "road.omega": (5, 60)},
    )
    same_rows(got, expected)


def test_diverged_cases_and_road_types_match_the_program(cli, tmp_path):
    args = "--preset bus-nl --road step --step 0.02 --grid road.type=sine,step "
    args += "--grid kt1=2e6,2e9 --metrics peak_a1,lift_off"
    expected = program_rows(cli, tmp_path, args)
    got = qcar.sweep(
        "bus-nl",
        "step",
        step=0.02,
        grid={"road.type": ["sine", "step"], "kt1": [2e6, 2e9]},
        metrics=["peak_a1", "lift_off"],
    )
    same_rows(got, expected)
    diverged = got["status"] != "ok"
    assert diverged.any() and got.loc[diverged, "peak_a1"].isna().all()
    assert got.loc[~diverged, "peak_a1"].notna().all()


def test_arrow_output_is_the_programs_parquet_table(cli, tmp_path):
    out = tmp_path / "s.parquet"
    cli(
        "sweep",
        "--road",
        "iso8608",
        "--grid",
        "road.class=B,D",
        "--grid",
        "c1=900,1800",
        "--metrics",
        "aw,min_wheel_load",
        "-o",
        str(out),
        "--quiet",
    )
    expected = pq.read_table(out)
    got = qcar.sweep(
        None,
        "iso8608",
        grid={"road.class": ["B", "D"], "c1": [900, 1800]},
        metrics=["aw", "min_wheel_load"],
        output="arrow",
    )
    assert got.column_names == expected.column_names
    for name in got.column_names:
        assert got[name].to_pylist() == expected[name].to_pylist(), name
    meta = expected.schema.metadata
    assert got.schema.metadata[b"qcar.units"] == meta[b"qcar.units"]
    assert got.schema.metadata[b"qcar.plan"] == meta[b"qcar.plan"]


def test_a_part_of_the_design_is_those_rows_of_the_whole():
    d = qcar.Design(
        "car",
        "step",
        sample="random",
        n=3000,
        ranges={"c1": (500, 3000)},
        metrics=["peak_a1", "aw"],
    )
    whole = d.run(threads=2)
    part = d.run(1024, 2560, threads=1)
    same_rows(part.reset_index(drop=True), whole.iloc[1024:2560].reset_index(drop=True))
    with pytest.raises(qcar.InvalidArgument, match="end"):
        d.run(0, 3001)


def test_progress_is_reported_and_reaches_the_total():
    seen = []
    qcar.sweep(
        sample="lhs",
        n=70_000,
        ranges={"c1": (500, 3000)},
        metrics=["peak_a1"],
        progress=lambda done, total: seen.append((done, total)),
        threads=1,
    )
    assert seen[-1] == (70_000, 70_000)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)
    assert len(seen) >= 2


def test_ctrl_c_stops_a_long_sweep_within_a_fraction_of_a_second():
    design = qcar.Design(
        sample="lhs", n=50_000_000, ranges={"c1": (500, 3000)}, metrics=["peak_a1"]
    )
    timer = threading.Timer(0.5, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        design.run()
    stopped = time.perf_counter() - start
    timer.join()
    # 50 million cases take minutes; the sweep stopped soon after the signal.
    assert 0.5 <= stopped < 1.0, stopped
    # The interpreter is fine afterwards.
    assert len(qcar.sweep(grid={"c1": [1e3, 2e3]}, metrics=["aw"])) == 2


def test_a_design_is_picklable_and_the_same_after():
    import pickle

    d = qcar.Design(
        qcar.Vehicle.preset("bus", c1=6000.0),
        roads.Iso8608(road_class="B"),
        grid={"road.seed": [1, 2]},
        metrics=["aw"],
        duration=2.0,
    )
    e = pickle.loads(pickle.dumps(d))
    assert e.record() == d.record() and len(e) == 2
    same_rows(e.run(), d.run())
