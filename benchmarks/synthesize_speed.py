"""Geometries per second of ``parallelgrasp synthesize``: 1 and 2 workers, with and without
the spring search, beside the same sweep computed in this process (no Dask).

    PYTHONPATH=src python benchmarks/synthesize_speed.py [--geometries 12] [--resolution 61]
        [--steps K2=4,K3=4,delta2=3,delta3=3,r=8]

Each sweep varies the palm diameter (the paper's hand, orientation slice). "work" is from the
first geometry submitted to the last stored; "wall" adds the cluster's start and the warm-up.
The speed-up is the 2-worker rate over the 1-worker rate; on a machine shared with other jobs
it is bounded by the cores actually free (printed: the load average before each run).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

from parallelgrasp.design import design_space, parse_steps
from parallelgrasp.model import load_hand
from parallelgrasp.synthesis import Settings, make_sweep, parse_vary, synthesize


def run(geometries: int, settings: Settings, workers: int) -> dict:
    sweep = make_sweep(None, {}, [parse_vary(f"palm_diameter=1.6:2.8:{geometries}")])
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        result = synthesize(sweep, settings, out, workers=workers)
        wall = time.perf_counter() - started
        dataset = result.store.dataset()
    return {
        "rate": result.geometries_per_second,
        "work": result.work_seconds,
        "wall": wall,
        "load": load,
        "shares": dataset["feasible_percent"].values.tolist(),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--geometries", type=int, default=12)
    parser.add_argument("--resolution", type=int, default=61)
    parser.add_argument("--steps", default="K2=4,K3=4,delta2=3,delta3=3,r=8")
    args = parser.parse_args()
    steps = tuple(parse_steps(args.steps, design_space(load_hand())).items())
    print(
        f"{args.geometries} geometries, orientation slice {args.resolution}^2, "
        f"{os.cpu_count()} CPUs; spring grid {args.steps}"
    )
    print(
        f"{'search':8s} {'workers':>8s} {'work [s]':>9s} {'wall [s]':>9s} {'geom/s':>8s} "
        f"{'speed-up':>9s} {'load':>5s}"
    )
    for search in ("none", "springs"):
        settings = Settings(resolution=args.resolution, search=search, steps=steps)
        results = {w: run(args.geometries, settings, w) for w in (0, 1, 2)}
        base = results[1]["rate"]
        for workers, r in results.items():
            label = "in-proc" if workers == 0 else str(workers)
            speed = r["rate"] / base if base else float("nan")
            print(
                f"{search:8s} {label:>8s} {r['work']:9.2f} {r['wall']:9.2f} {r['rate']:8.3f} "
                f"{speed:9.2f} {r['load']:5.1f}"
            )
        assert results[0]["shares"] == results[1]["shares"] == results[2]["shares"]
    print("every run gave the same feasible shares")


if __name__ == "__main__":
    main()
