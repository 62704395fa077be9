"""The Dask sweep writes the local sweep's rows, bit for bit, and resumes."""

from __future__ import annotations

import os

import numpy as np
import pandas as pd
import pytest
import qcar
import qcar.distributed as qd

distributed = pytest.importorskip("dask.distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def design():
    return qcar.Design(
        "car-nl",
        qcar.roads.Iso8608(speed=15.0),
        sample="lhs",
        n=5000,
        seed=3,
        ranges={"c1": (500, 3000), "road.seed": (0, 3)},
        metrics=["aw", "rms_tyre_load", "lift_off"],
        duration=2.0,
    )


def assert_same(got: pd.DataFrame, expected: pd.DataFrame):
    assert list(got.columns) == list(expected.columns)
    for c in got.columns:
        a, b = got[c], expected[c]
        if isinstance(b.dtype, pd.CategoricalDtype):
            assert a.astype(str).tolist() == b.astype(str).tolist(), c
        else:
            assert a.dtype == b.dtype, c
            np.testing.assert_array_equal(a.to_numpy(), b.to_numpy(), err_msg=c)


def test_the_dask_sweep_equals_the_local_sweep(client, tmp_path):
    d = design()
    out = str(tmp_path / "results")
    ddf = qd.sweep(d, client=client, out=out, partition_size=1000)
    files = sorted(f for f in os.listdir(out) if f.startswith("part-"))
    assert len(files) == 5  # 1000 rounded up to 1024 cases a partition
    local = d.run()
    assert_same(qd.read(out), local)
    assert_same(ddf.compute().sort_values("case", ignore_index=True), local)
    assert qd.read(out).attrs["units"] == local.attrs["units"]


def test_a_rerun_keeps_valid_partitions_and_rewrites_the_others(client, tmp_path):
    d = design()
    out = str(tmp_path / "results")
    qd.sweep(d, client=client, out=out, partition_size=2048)
    files = sorted(os.path.join(out, f) for f in os.listdir(out) if f.startswith("part-"))
    stamps = {f: os.stat(f).st_mtime_ns for f in files}
    os.remove(files[0])
    with open(files[1], "r+b") as f:  # cut off: no footer
        f.truncate(100)
    qd.sweep(d, client=client, out=out)
    assert os.stat(files[2]).st_mtime_ns == stamps[files[2]]
    assert os.path.exists(files[0])
    assert_same(qd.read(out), d.run())


def test_another_sweep_or_size_in_the_same_folder_is_refused(client, tmp_path):
    out = str(tmp_path / "results")
    qd.sweep(design(), client=client, out=out, partition_size=2048)
    other = qcar.Design(grid={"c1": [1e3, 2e3]}, metrics=["aw"])
    with pytest.raises(ValueError, match="another sweep"):
        qd.sweep(other, client=client, out=out)
    with pytest.raises(ValueError, match="partition_size"):
        qd.sweep(design(), client=client, out=out, partition_size=4096)


def test_an_fsspec_url_is_a_dataset_folder(client, tmp_path):
    d = qcar.Design(grid={"c1": np.linspace(500, 3000, 1500)}, metrics=["aw", "peak_a1"])
    url = (tmp_path / "by-url").as_uri()  # file:///...
    qd.sweep(d, client=client, out=url, partition_size=512)
    assert len([f for f in os.listdir(tmp_path / "by-url") if f.startswith("part-")]) == 3
    assert_same(qd.read(url), d.run())
