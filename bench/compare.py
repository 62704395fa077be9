#!/usr/bin/env python3
"""Compare qcar's batch engine with SciPy's solve_ivp and a numba RK4 on this machine.

Every engine runs the same case: the study's linear car (or its non-linear variant) over
the 0.15 m, 30 rad/s sine road for 5 s, RK4 at h = 0.005 s (solve_ivp: its default RK45
with rtol 1e-6, sampled every 0.005 s), with the peak sprung acceleration computed from
the samples. Throughput is cases per second on one core, the best of a few repetitions.
qcar is timed twice: with the metrics that need no filter (peaks, r.m.s. values, wheel
load, lift-off: the comparable set) and with all 13, the Wk-weighted a_w and VDV included.

    python3 bench/compare.py            # creates bench/.venv with numpy, scipy, numba, qcar
    python3 bench/compare.py --quick    # fewer cases (a rough figure in seconds)

It builds qcar in release mode if needed (cargo build --release -p qcar-cli) and calls
its hidden `qcar bench-batch` entry point. It also calls qcar from Python directly, in
the same process as numba and SciPy: `qcar.sweep` over the same kind of cases (k1 and c1
within +-20 %, the metrics without a_w and VDV) and `qcar.run` one case per call (the
Python package, installed into bench/.venv from crates/qcar-py). Not part of the test
suite.
"""
import argparse
import json
import os
import subprocess
import sys
import time
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VENV = Path(__file__).resolve().parent / ".venv"
PACKAGES = ["numpy", "scipy", "numba"]
# The Python package of this checkout (pip builds it with cargo, in release mode).
QCAR_PY = ROOT / "crates" / "qcar-py"

# The study's presets (see `qcar presets`): car and car-nl.
CAR = dict(ms=250.0, mus=40.0, k1=15000.0, c1=1000.0, kt1=150000.0)


def ensure_venv():
    """Re-run this script inside bench/.venv, creating it on first use."""
    if Path(sys.prefix).resolve() == VENV.resolve():
        return
    py = VENV / "bin" / "python"
    if not py.exists():
        print(f"creating {VENV} with {', '.join(PACKAGES)} ...", file=sys.stderr)
        venv.create(VENV, with_pip=True)
        subprocess.check_call([str(py), "-m", "pip", "install", "-q", *PACKAGES])
    has_qcar = subprocess.run([str(py), "-c", "import qcar"], check=False,
                              capture_output=True).returncode == 0
    if not has_qcar:
        print(f"installing qcar from {QCAR_PY} into {VENV} ...", file=sys.stderr)
        subprocess.check_call([str(py), "-m", "pip", "install", "-q", str(QCAR_PY)])
    os.execv(str(py), [str(py), *sys.argv])


def qcar_binary():
    exe = ROOT / "target" / "release" / "qcar"
    subprocess.check_call(["cargo", "build", "--release", "-q", "-p", "qcar-cli"], cwd=ROOT)
    return exe


def presets(exe):
    """Parameters of the car and car-nl presets, read from `qcar presets`."""
    out = subprocess.run([str(exe), "presets", "--json"], capture_output=True, text=True)
    if out.returncode == 0:
        try:
            data = json.loads(out.stdout)
            return {p["name"]: p["parameters"] for p in data}
        except (ValueError, KeyError, TypeError):
            pass
    return None


def qcar_rate(exe, model, isa, threads, cases, method="rk4", metrics="unweighted"):
    preset = "car" if model == "linear" else "car-nl"
    cmd = [str(exe), "bench-batch", "--cases", str(cases), "--preset", preset,
           "--model", model, "--method", method, "--threads", str(threads), "--isa", isa,
           "--metrics", metrics]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        return None
    return json.loads(out.stdout)["cases_per_s"]


def cars(n, p):
    """The bench-batch cases: k1 and c1 spread by +-20 %."""
    return [(0.8 + 0.4 * i / n) for i in range(n)]


def scipy_rate(p, n, nonlinear):
    import numpy as np
    from scipy.integrate import solve_ivp

    t_eval = np.arange(0, 1001) * 0.005

    def one(f):
        k1, c1 = p["k1"] * f, p["c1"] * (2 - f)

        def rhs(t, y):
            x1, v1, x2, v2 = y
            r = 0.15 * np.sin(30 * t)
            d, w, e = x1 - x2, v1 - v2, x2 - r
            fs = d * (k1 + d * (p["k2"] + d * (p["k3"] + d * p["k4"]))) + w * (c1 + w * (p["c2"] + w * p["c3"])) if nonlinear else k1 * d + c1 * w
            ft = e * (p["kt1"] + e * p["kt2"]) if nonlinear else p["kt1"] * e
            return [v1, -fs / p["ms"], v2, (fs - ft) / p["mus"]]

        s = solve_ivp(rhs, (0, 5), [0, 0, 0, 0], t_eval=t_eval, rtol=1e-6, atol=1e-9)
        return s.y[1].max()

    t0 = time.perf_counter()
    for f in cars(n, p):
        one(f)
    return n / (time.perf_counter() - t0)


def numba_rate(p, n, nonlinear, repeat=3):
    import numpy as np
    from numba import njit

    @njit(cache=False, fastmath=False)
    def rhs(t, x1, v1, x2, v2, ms, mus, k1, c1, k2, k3, k4, c2, c3, kt1, kt2, nl):
        r = 0.15 * np.sin(30.0 * t)
        d, w, e = x1 - x2, v1 - v2, x2 - r
        if nl:
            fsus = d * (k1 + d * (k2 + d * (k3 + d * k4))) + w * (c1 + w * (c2 + w * c3))
            ft = e * (kt1 + e * kt2)
        else:
            fsus = k1 * d + c1 * w
            ft = kt1 * e
        return -fsus / ms, (fsus - ft) / mus

    @njit(cache=False, fastmath=False)
    def run(ms, mus, k1s, c1s, k2, k3, k4, c2, c3, kt1, kt2, nl, out):
        h = 0.005
        for j in range(k1s.shape[0]):
            k1, c1 = k1s[j], c1s[j]
            x1 = v1 = x2 = v2 = 0.0
            peak = 0.0
            for k in range(1000):
                t = k * h
                a1, a2 = rhs(t, x1, v1, x2, v2, ms, mus, k1, c1, k2, k3, k4, c2, c3, kt1, kt2, nl)
                peak = max(peak, abs(a1))
                b1, b2 = rhs(t + 0.5 * h, x1 + 0.5 * h * v1, v1 + 0.5 * h * a1, x2 + 0.5 * h * v2, v2 + 0.5 * h * a2,
                             ms, mus, k1, c1, k2, k3, k4, c2, c3, kt1, kt2, nl)
                u1, u2 = v1 + 0.5 * h * a1, v2 + 0.5 * h * a2
                c1_, c2_ = rhs(t + 0.5 * h, x1 + 0.5 * h * u1, v1 + 0.5 * h * b1, x2 + 0.5 * h * u2, v2 + 0.5 * h * b2,
                               ms, mus, k1, c1, k2, k3, k4, c2, c3, kt1, kt2, nl)
                w1, w2 = v1 + 0.5 * h * b1, v2 + 0.5 * h * b2
                d1, d2 = rhs(t + h, x1 + h * w1, v1 + h * c1_, x2 + h * w2, v2 + h * c2_,
                             ms, mus, k1, c1, k2, k3, k4, c2, c3, kt1, kt2, nl)
                z1, z2 = v1 + h * c1_, v2 + h * c2_
                x1 += h / 6.0 * (v1 + 2.0 * (u1 + w1) + z1)
                x2 += h / 6.0 * (v2 + 2.0 * (u2 + w2) + z2)
                v1 += h / 6.0 * (a1 + 2.0 * (b1 + c1_) + d1)
                v2 += h / 6.0 * (a2 + 2.0 * (b2 + c2_) + d2)
            out[j] = peak

    f = np.array(cars(n, p))
    k1s, c1s = p["k1"] * f, p["c1"] * (2 - f)
    out = np.zeros(n)
    args = (p["ms"], p["mus"], k1s, c1s, p["k2"], p["k3"], p["k4"], p["c2"], p["c3"], p["kt1"], p["kt2"], nonlinear, out)
    run(p["ms"], p["mus"], k1s[:8], c1s[:8], p["k2"], p["k3"], p["k4"], p["c2"], p["c3"], p["kt1"], p["kt2"], nonlinear, out[:8])  # compile
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        run(*args)
        best = min(best, time.perf_counter() - t0)
    return n / best


def python_sweep_rate(model, n, repeat=3):
    """`qcar.sweep` from Python on one thread, the DataFrame returned included."""
    import qcar

    preset = "car" if model == "linear" else "car-nl"
    p = qcar.Vehicle.preset(preset).parameters
    unweighted = [m for m, _, _ in qcar.METRICS if m not in ("aw", "vdv")]
    design = qcar.Design(preset, "sine:amplitude=0.15,omega=30", sample="lhs", n=n,
                         ranges={"k1": (0.8 * p["k1"], 1.2 * p["k1"]),
                                 "c1": (0.8 * p["c1"], 1.2 * p["c1"])},
                         metrics=unweighted)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        design.run(threads=1)
        best = min(best, time.perf_counter() - t0)
    return n / best


def python_run_rate(model, n):
    """`qcar.run` from Python, one case per call, the peak of a1 read from its array."""
    import qcar

    car = qcar.Vehicle.preset("car" if model == "linear" else "car-nl")
    road = qcar.roads.Sine(amplitude=0.15, omega=30.0)
    t0 = time.perf_counter()
    for _ in range(n):
        abs(qcar.run(car, road).sprung_acceleration).max()
    return n / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer cases")
    args = ap.parse_args()
    ensure_venv()
    exe = qcar_binary()
    got = presets(exe)
    base = {"car": dict(CAR, k2=0.0, k3=0.0, k4=0.0, c2=0.0, c3=0.0, kt2=0.0)}
    if got:
        base = got
    n_q = 50_000 if args.quick else 400_000
    n_scipy = 5 if args.quick else 30
    n_numba = 2_000 if args.quick else 20_000

    isas = []
    for isa in ["avx512", "avx2", "portable"]:
        if qcar_rate(exe, "linear", isa, 1, 1000) is not None:
            isas.append(isa)
    rows = []
    for model in ["linear", "nonlinear"]:
        p = base.get("car" if model == "linear" else "car-nl", base["car"])
        p = {k: float(p.get(k, 0.0)) for k in ["ms", "mus", "k1", "k2", "k3", "k4", "c1", "c2", "c3", "kt1", "kt2"]}
        nl = model == "nonlinear"
        scipy = scipy_rate(p, n_scipy, nl)
        numba = numba_rate(p, n_numba, nl)
        rows.append((model, "SciPy solve_ivp (RK45)", 1, scipy))
        rows.append((model, "numba RK4", 1, numba))
        rows.append((model, "qcar.run from Python, a case a call", 1,
                     python_run_rate(model, n_numba // 4)))
        rows.append((model, "qcar.sweep from Python", 1, python_sweep_rate(model, n_q)))
        for isa in isas:
            rows.append((model, f"qcar batch RK4, {isa}", 1, qcar_rate(exe, model, isa, 1, n_q)))
            rows.append((model, f"qcar batch RK4, {isa}, all 13", 1,
                         qcar_rate(exe, model, isa, 1, n_q, metrics="all")))
        rows.append((model, f"qcar batch RK4, {isas[0]}", 2, qcar_rate(exe, model, isas[0], 2, n_q)))
        if model == "linear":
            rows.append((model, f"qcar batch exact, {isas[0]}", 1, qcar_rate(exe, model, isas[0], 1, n_q, "exact")))
    print(f"5 s car sine case, h = 0.005 s, peak metrics (qcar: all but a_w and VDV unless "
          f"'all 13'); {os.cpu_count()} logical CPUs")
    print(f"{'model':<10} {'engine':<36} {'threads':>7} {'cases/s':>12} {'vs numba':>9} {'vs SciPy':>9}")
    ref = {}
    for model, engine, threads, rate in rows:
        if engine.startswith("numba"):
            ref[(model, "numba")] = rate
        if engine.startswith("SciPy"):
            ref[(model, "scipy")] = rate
    for model, engine, threads, rate in rows:
        if rate is None:
            continue
        print(f"{model:<10} {engine:<36} {threads:>7} {rate:>12,.0f} "
              f"{rate / ref[(model, 'numba')]:>8.1f}x {rate / ref[(model, 'scipy')]:>8.0f}x")


if __name__ == "__main__":
    main()
