#!/usr/bin/env python3
"""The Python package's speed against the Rust it calls, measured in one run.

- `qcar.run`: the wall time of the Python call beside the engine's own time for the
  same call (`Response.engine_time`: building and validating the scenario, simulating),
  the study's car on its sine road, RK4 at 0.005 s for 5 s; the overhead is their
  difference (median of many calls).
- `qcar.sweep` against the `qcar sweep` program on the same cases (a Latin hypercube
  of linear cars, four peak metrics; the program writes CSV to a file, Python returns
  the DataFrame), on 1 and 2 threads, alternating, best of three.
- `qcar.distributed.sweep` of the same design on a Dask LocalCluster of two workers
  against one (one thread each), Parquet written to a temporary folder.

    python3 bench/python.py [--cases N] [--dask-cases N] [--qcar PATH]

Run it in an environment with the package installed (pip install "./crates/qcar-py[all]");
it builds the program in release mode unless --qcar names one. Prints the CPU model and
every ratio. Not part of the test suite.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import qcar

ROOT = Path(__file__).resolve().parent.parent
RANGES = {"k1": (17200.0, 25800.0), "c1": (1120.0, 1680.0)}
METRICS = ["peak_x1", "peak_v1", "peak_a1", "peak_x2"]
ROAD = "sine:amplitude=0.15,omega=30"


def cpu_model() -> str:
    out = subprocess.run(["lscpu"], check=False, capture_output=True, text=True).stdout
    for line in out.splitlines():
        if line.startswith("Model name:"):
            return line.split(":", 1)[1].strip()
    return "unknown CPU"


def bench_run(n: int) -> None:
    car, road = qcar.Vehicle.preset("car"), qcar.roads.Sine(amplitude=0.15, omega=30.0)
    for _ in range(200):
        qcar.run(car, road)
    walls, engines = [], []
    for _ in range(n):
        t0 = time.perf_counter()
        r = qcar.run(car, road)
        walls.append(time.perf_counter() - t0)
        engines.append(r.engine_time)
    wall, engine = statistics.median(walls), statistics.median(engines)
    over = statistics.median(w - e for w, e in zip(walls, engines))
    print(
        f"qcar.run, car on the sine road, {n} calls (medians): Python {wall * 1e6:.1f} us, "
        f"engine {engine * 1e6:.1f} us, overhead {over * 1e6:.1f} us"
    )


def bench_sweep(exe: str, cases: int) -> None:
    design = qcar.Design(
        "car", ROAD, sample="lhs", n=cases, seed=1, ranges=RANGES, metrics=METRICS
    )
    cmd = [
        exe,
        "sweep",
        "--preset",
        "car",
        "--road",
        ROAD,
        "--sample",
        "lhs",
        "--n",
        str(cases),
        "--seed",
        "1",
        "--metrics",
        ",".join(METRICS),
        "--quiet",
    ]
    for k, (lo, hi) in RANGES.items():
        cmd += ["--range", f"{k}={lo}:{hi}"]
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "sweep.csv")
        for threads in (1, 2):
            py, cli = [], []
            for _ in range(3):
                t0 = time.perf_counter()
                subprocess.run([*cmd, "--threads", str(threads), "-o", out], check=True)
                cli.append(cases / (time.perf_counter() - t0))
                t0 = time.perf_counter()
                df = design.run(threads=threads)
                py.append(cases / (time.perf_counter() - t0))
                assert len(df) == cases
                del df
            print(
                f"sweep of {cases} cases, {threads} thread(s): qcar sweep {max(cli):,.0f} "
                f"cases/s, qcar.sweep {max(py):,.0f} cases/s, ratio {max(py) / max(cli):.3f}"
            )


def _cpu_seconds() -> float:
    import resource

    use = resource.getrusage(resource.RUSAGE_SELF)
    return use.ru_utime + use.ru_stime


def bench_dask(cases: int) -> None:
    import qcar.distributed as qd
    from dask.distributed import Client, LocalCluster

    design = qcar.Design(
        "car", ROAD, sample="lhs", n=cases, seed=1, ranges=RANGES, metrics=METRICS
    )
    rates: dict = {}
    per_cpu: dict = {}
    for workers in (1, 2, 1, 2):
        with (
            LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
            ) as cluster,
            Client(cluster) as client,
        ):
            client.submit(len, design).result()  # workers up and the package imported
            with tempfile.TemporaryDirectory() as tmp:
                cpu0 = sum(client.run(_cpu_seconds).values())
                t0 = time.perf_counter()
                qd.sweep(
                    design,
                    client=client,
                    out=os.path.join(tmp, "out"),
                    partition_size=cases // 16,
                )
                rate = cases / (time.perf_counter() - t0)
                cpu = sum(client.run(_cpu_seconds).values()) - cpu0
        rates[workers] = max(rates.get(workers, 0.0), rate)
        per_cpu[workers] = max(per_cpu.get(workers, 0.0), cases / cpu)
    print(
        f"Dask sweep of {cases} cases: 1 worker {rates[1]:,.0f} cases/s, 2 workers "
        f"{rates[2]:,.0f} cases/s, ratio {rates[2] / rates[1]:.2f}; cases per CPU second "
        f"of the workers: 1 worker {per_cpu[1]:,.0f}, 2 workers {per_cpu[2]:,.0f}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--cases", type=int, default=1_000_000)
    ap.add_argument("--dask-cases", type=int, default=1_000_000)
    ap.add_argument("--runs", type=int, default=5000)
    ap.add_argument("--dask-only", action="store_true", help="the Dask figures alone")
    ap.add_argument(
        "--qcar", help="the qcar program (default: build it in release mode)"
    )
    args = ap.parse_args()
    exe = args.qcar
    if exe is None and not args.dask_only:
        subprocess.run(
            ["cargo", "build", "--release", "-q", "-p", "qcar-cli"],
            cwd=ROOT,
            check=True,
        )
        target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
        exe = str(target / "release" / "qcar")
    print(f"{cpu_model()}, {os.cpu_count()} logical CPUs, qcar {qcar.__version__}")
    if not args.dask_only:
        bench_run(args.runs)
        bench_sweep(exe, args.cases)
    bench_dask(args.dask_cases)


if __name__ == "__main__":
    main()
