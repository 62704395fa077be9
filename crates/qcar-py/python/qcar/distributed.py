"""Sweeps on a Dask cluster: one task per partition of cases, one Parquet file each.

``sweep(design, client=client, out="results/")`` cuts the design's cases into
partitions by case number, runs each partition as one Dask task that calls qcar's batch
engine on its worker, and writes the partition's rows to ``out/part-<first case>.parquet``
(``out`` a local folder or any fsspec URL: ``s3://bucket/sweep``, ``gs://...``). A
rerun skips the partitions already written and valid, so an interrupted sweep resumes.
The dataset holds exactly the rows of the single-machine :func:`qcar.sweep`, bit for
bit: :func:`read` opens it as a pandas DataFrame, :func:`open_dataset` as a
``dask.dataframe``.
"""

from __future__ import annotations

import json
import math
import posixpath
import uuid
from typing import Any, Dict, List, Optional, Tuple

from .sweep import SLICE, Design

__all__ = ["sweep", "read", "open_dataset", "partitions"]

#: The file at the dataset's root recording which sweep its partitions belong to.
MANIFEST = "_qcar_sweep.json"
#: Metadata keys of each partition file (beside ``qcar.plan`` and ``qcar.units``).
PARTITION_KEY = "qcar.partition"


def partitions(cases: int, size: int) -> List[Tuple[int, int]]:
    """Case ranges ``[(start, end), ...]`` of ``size`` cases each (the last shorter)."""
    return [(a, min(a + size, cases)) for a in range(0, cases, size)]


def _fs(out: str, storage_options: Optional[Dict[str, Any]]) -> Tuple[Any, str]:
    import fsspec

    fs, path = fsspec.core.url_to_fs(out, **(storage_options or {}))
    return fs, path.rstrip("/")


def _name(start: int) -> str:
    return f"part-{start:015d}.parquet"


def _valid(fs: Any, path: str, record: str, start: int, end: int) -> bool:
    """Whether ``path`` is a whole partition file of this plan holding cases
    ``start..end``."""
    import pyarrow.parquet as pq

    try:
        with fs.open(path, "rb") as f:
            meta = pq.read_metadata(f)
    except Exception:  # missing, cut off or not Parquet: written again
        return False
    kv = meta.metadata or {}
    part = json.loads(kv.get(PARTITION_KEY.encode(), b"{}"))
    return (
        kv.get(b"qcar.plan", b"").decode() == record
        and part.get("start") == start
        and part.get("end") == end
        and meta.num_rows == end - start
    )


def _run_partition(
    design: Design,
    start: int,
    end: int,
    out: str,
    storage_options: Optional[Dict[str, Any]],
    threads: int,
) -> Tuple[int, bool]:
    """Run cases ``start..end`` and write them (one Dask task); ``(start, ran)``, with
    ``ran`` False when a valid file was there already."""
    import pyarrow.parquet as pq

    fs, root = _fs(out, storage_options)
    path = posixpath.join(root, _name(start))
    record = design.record()
    if _valid(fs, path, record, start, end):
        return start, False
    table = design.run(start, end, threads=threads, output="arrow")
    meta = dict(table.schema.metadata or {})
    meta[PARTITION_KEY.encode()] = json.dumps({"start": start, "end": end}).encode()
    table = table.replace_schema_metadata(meta)
    # Written beside the target, then moved onto it: a partition file is whole or absent.
    tmp = posixpath.join(root, f".{_name(start)}.tmp")
    with fs.open(tmp, "wb") as f:
        pq.write_table(table, f, compression="snappy")
    fs.mv(tmp, path)
    return start, True


def sweep(
    design: Design,
    client: Any = None,
    out: str = "results",
    *,
    partition_size: Optional[int] = None,
    storage_options: Optional[Dict[str, Any]] = None,
    threads_per_task: int = 1,
    progress: bool = False,
) -> Any:
    """Run ``design`` on the Dask cluster of ``client`` (default: the current client)
    and write its rows as a Parquet dataset in ``out`` (a folder or fsspec URL; the
    filesystem's options in ``storage_options``).

    ``partition_size`` cases per task (default: about four partitions per worker, at
    most 262 144 cases; rounded up to a multiple of 512 so that every partition's rows
    are bit for bit the single-machine sweep's). ``threads_per_task`` engine threads per
    task (match the workers' ``threads_per_worker``). Partitions already in ``out`` from
    the same sweep and valid are kept (resume); a folder holding another sweep's
    partitions, or cut at another size, is refused. Returns the dataset as a
    ``dask.dataframe`` (see :func:`open_dataset`).
    """
    from dask.distributed import default_client

    if not isinstance(design, Design):
        raise TypeError(f"design must be a qcar.Design, got {type(design).__name__}")
    client = client or default_client()
    cases = len(design)
    record = design.record()
    fs, root = _fs(out, storage_options)
    fs.makedirs(root, exist_ok=True)
    manifest = posixpath.join(root, MANIFEST)
    stored = json.loads(fs.cat_file(manifest)) if fs.exists(manifest) else None
    if partition_size is None:
        if stored is not None:
            partition_size = int(stored["partition_size"])
        else:
            workers = max(1, len(client.scheduler_info().get("workers", {})))
            partition_size = min(262_144, math.ceil(cases / (4 * workers)))
    if (
        isinstance(partition_size, bool)
        or not isinstance(partition_size, int)
        or partition_size < 1
    ):
        raise ValueError(
            f"invalid partition_size = {partition_size!r}: expected a whole number >= 1"
        )
    size = SLICE * math.ceil(partition_size / SLICE)
    if stored is not None:
        if stored["plan"] != record:
            raise ValueError(
                f"invalid out = {out}: expected a folder empty or holding this sweep's "
                "partitions (it holds another sweep's; write elsewhere, or remove it)"
            )
        if int(stored["partition_size"]) != size:
            raise ValueError(
                f"invalid partition_size = {partition_size}: expected "
                f"{stored['partition_size']}, the size of the partitions already in {out}"
            )
    else:
        fs.pipe_file(manifest, json.dumps({"plan": record, "partition_size": size}).encode())
    parts = partitions(cases, size)
    # The design is sent once and shared by every task, under a key of its own
    # (hash=False): a rerun of the same design must not meet the release of the
    # earlier call's copy.
    [shared] = client.scatter([design], broadcast=True, hash=False)
    # Task names: the plan's hash and the partition, with a token of this call so that
    # a rerun never meets the tasks of an earlier one.
    name = f"qcar-{json.loads(record)['fnv1a64']}-{uuid.uuid4().hex[:8]}"
    futures = [
        client.submit(
            _run_partition,
            shared,
            a,
            b,
            out,
            storage_options,
            threads_per_task,
            key=f"{name}-{a}",
            pure=False,
        )
        for a, b in parts
    ]
    if progress:
        from dask.distributed import progress as show

        show(futures)
    client.gather(futures)
    return open_dataset(out, storage_options=storage_options)


def open_dataset(out: str, storage_options: Optional[Dict[str, Any]] = None) -> Any:
    """The sweep's dataset in ``out`` as a ``dask.dataframe``, one partition per file, in
    case order."""
    import dask.dataframe as dd

    return dd.read_parquet(out, storage_options=storage_options, index=False)


def read(out: str, storage_options: Optional[Dict[str, Any]] = None) -> Any:
    """The sweep's dataset in ``out`` as one pandas DataFrame in case order, as
    :func:`qcar.sweep` returns it."""
    import pandas as pd
    import pyarrow.parquet as pq

    fs, root = _fs(out, storage_options)
    files = sorted(
        p for p in fs.ls(root, detail=False) if posixpath.basename(p).startswith("part-")
    )
    tables = []
    for p in files:
        with fs.open(p, "rb") as f:
            tables.append(pq.read_table(f))
    if not tables:
        raise ValueError(f"invalid out = {out}: expected a folder holding a sweep's partitions")
    import pyarrow as pa

    table = pa.concat_tables(tables, promote_options="permissive").unify_dictionaries()
    units = json.loads((table.schema.metadata or {}).get(b"qcar.units", b"{}"))
    df = table.to_pandas()
    for c in df.columns:
        if isinstance(df[c].dtype, pd.CategoricalDtype):
            df[c] = df[c].cat.remove_unused_categories()
    df.attrs["units"] = units
    return df
