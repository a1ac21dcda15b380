"""Geometries per second of ``parallelgrasp synthesize``: 1 and 2 workers, with and without
the spring search, beside the same sweep computed in this process (no Dask).

    PYTHONPATH=src python benchmarks/synthesize_speed.py [--geometries 40] [--resolution 61]
        [--steps K2=4,K3=4,delta2=3,delta3=3,r=8] [--repeat 2]

Each sweep varies the palm diameter (the paper's hand, orientation slice); every run computes
the same sweep in this process. "work" is from the first geometry submitted to the last stored;
"wall" adds the cluster's start and the warm-up. "cpu/g" is the CPU time of this process (with
the LocalCluster's scheduler) and of the workers over the work, per geometry: it does not
depend on the machine's load, and equal values for 1 and 2 workers mean the second worker adds
no work of its own. The speed-up is the 2-worker rate over the 1-worker rate of the same
repetition. Every model is rebuilt in every run (this process's xacro cache is cleared).

On a shared machine a run can only use the CPU the kernel gives this process and its children:
"free" is measured just before each run by two busy processes for half a second (2.0 on an idle
2-core machine). Linux groups a session's processes (sched_autogroup) and shares the CPU
between sessions, so with other busy sessions two workers may get no more than one: then no
speed-up is possible, whatever the program does, and the table says so.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import sys
import tempfile
import time

from parallelgrasp.design import design_space, parse_steps
from parallelgrasp.model import load_hand
from parallelgrasp.model.xacro_source import _expand_cached
from parallelgrasp.synthesis import Settings, make_sweep, parse_vary, synthesize

CALIBRATION_SECONDS = 0.5


def _spin(seconds: float, queue) -> None:
    started, cpu = time.perf_counter(), time.process_time()
    while time.perf_counter() - started < seconds:
        pass
    queue.put(time.process_time() - cpu)


def free_cores(processes: int = 2, seconds: float = CALIBRATION_SECONDS) -> float:
    """CPU cores this session gets now: the CPU two busy processes receive over wall time."""
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    spinners = [context.Process(target=_spin, args=(seconds, queue)) for _ in range(processes)]
    for spinner in spinners:
        spinner.start()
    got = sum(queue.get() for _ in spinners)
    for spinner in spinners:
        spinner.join()
    return got / seconds


def run(geometries: int, settings: Settings, workers: int) -> dict:
    sweep = make_sweep(None, {}, [parse_vary(f"palm_diameter=1.6:2.8:{geometries}")])
    free, load = free_cores(), os.getloadavg()[0]
    _expand_cached.cache_clear()  # an in-process run would reuse the models of the last one
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        result = synthesize(sweep, settings, out, workers=workers)
        wall = time.perf_counter() - started
        dataset = result.store.dataset()
    return {
        "rate": result.geometries_per_second,
        "work": result.work_seconds,
        "wall": wall,
        "cpu": result.cpu_seconds / max(result.computed, 1),
        "cores": result.cpu_seconds / result.work_seconds if result.work_seconds else 0.0,
        "free": free,
        "load": load,
        "shares": dataset["feasible_percent"].values.tolist(),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--geometries", type=int, default=40)
    parser.add_argument("--resolution", type=int, default=61)
    parser.add_argument("--steps", default="K2=4,K3=4,delta2=3,delta3=3,r=8")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--search", choices=("none", "springs", "both"), default="both")
    args = parser.parse_args()
    sys.stdout.reconfigure(line_buffering=True)  # each row as it is measured
    steps = tuple(parse_steps(args.steps, design_space(load_hand())).items())
    print(
        f"{args.geometries} geometries, orientation slice {args.resolution}^2, "
        f"{os.cpu_count()} CPUs; spring grid {args.steps}; {args.repeat} repetitions"
    )
    print(
        f"{'search':8s} {'workers':>8s} {'work [s]':>9s} {'wall [s]':>9s} {'geom/s':>8s} "
        f"{'cpu/g [ms]':>10s} {'cores used':>10s} {'free':>5s} {'load':>5s} {'speed-up':>9s}"
    )
    searches = ("none", "springs") if args.search == "both" else (args.search,)
    shares = None
    for search in searches:
        settings = Settings(resolution=args.resolution, search=search, steps=steps)
        speedups = []
        for _ in range(args.repeat):
            results = {w: run(args.geometries, settings, w) for w in (0, 1, 2)}
            base = results[1]["rate"]
            for workers, r in results.items():
                label = "in-proc" if workers == 0 else str(workers)
                speed = r["rate"] / base if base else float("nan")
                print(
                    f"{search:8s} {label:>8s} {r['work']:9.2f} {r['wall']:9.2f} {r['rate']:8.3f} "
                    f"{1e3 * r['cpu']:10.0f} {r['cores']:10.2f} {r['free']:5.2f} "
                    f"{r['load']:5.1f} {speed:9.2f}"
                )
                shares = shares or {}
                assert shares.setdefault(search, r["shares"]) == r["shares"]
            speedups.append(results[2]["rate"] / base)
        print(
            f"{search}: 2 workers / 1 worker = {min(speedups):.2f} to {max(speedups):.2f} "
            f"over {args.repeat} repetitions"
        )
    print("every run of a search gave the same feasible shares")


if __name__ == "__main__":
    main()
