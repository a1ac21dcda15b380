"""Cost of ``explore --require stable`` beside the plain design search, in one process.

    PYTHONPATH=src python benchmarks/explore_stable_speed.py [--slice orientation]
        [--actuator-model position,force,position,force,position,force]

Both run the grid search of ``parallelgrasp explore`` (the default grid, 248,430 sets, over
the default sample of the slice), each once from a fresh process state (loading its compiled
loop) and once warm: the plain search counts the feasible grasps, the stable one the
feasible grasps whose restricted stiffness is positive definite (a Cholesky per feasible
pair). The stable counts never exceed the plain ones, set by set (checked).
"""

from __future__ import annotations

import argparse
import os

import numpy as np
from explore_speed import measured

from parallelgrasp import PAPER_LOAD, load_hand, make_slice
from parallelgrasp.design import design_grid, design_space
from parallelgrasp.design.checkpoint import Checkpoint
from parallelgrasp.design.grid_search import search_grid
from parallelgrasp.design.sample import DEFAULT_STRIDE, sample_grasps
from parallelgrasp.design.stable import StabilityRequirement
from parallelgrasp.statics import hand_actuation
from parallelgrasp.stiffness import actuator_models
from parallelgrasp.workspace import reachable_grasps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slice", choices=("orientation", "position"), default="orientation")
    parser.add_argument("--actuator-model", default="position,force,position,force,position,force")
    args = parser.parse_args()

    hand = load_hand()
    workspace_slice = make_slice(hand, args.slice)
    _, grasps = reachable_grasps(hand, workspace_slice.poses)
    sample = sample_grasps(hand, workspace_slice, grasps, "whole", DEFAULT_STRIDE)
    grid = design_grid(space=design_space(hand))
    models = actuator_models(args.actuator_model, hand_actuation(hand, "cable", 1.0))
    evaluations = grid.parameter_sets * len(sample.indices)
    print(
        f"{args.slice} slice: {grid.parameter_sets:,} parameter sets x {len(sample.indices):,} "
        f"sampled grasps = {evaluations:,} evaluations; actuator model {args.actuator_model}; "
        f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at start"
    )

    def search(stability):
        empty = Checkpoint(
            {},
            np.zeros(len(grid.values["r"]), bool),
            np.zeros(grid.shape, np.int64),
            np.zeros(grid.shape),
            0.0,
        )
        return search_grid(
            hand, sample, grid, hand.friction, PAPER_LOAD, empty, stability=stability
        )

    rows, states = [], {}
    for name, stability in (("plain", None), ("stable", StabilityRequirement(models))):
        for run in ("first run", "warm"):
            state, wall, cpu, peak = measured(lambda s=stability: search(s))
            rows.append((f"{name}, {run}", wall, cpu, peak))
            states[name] = state
    print(f"{'':20s} {'seconds':>8s} {'cpu s':>7s} {'eval/s':>10s} {'peak RSS MiB':>13s}")
    for label, wall, cpu, peak in rows:
        print(f"{label:20s} {wall:8.2f} {cpu:7.2f} {evaluations / wall:10.3g} {peak / 2**20:13.0f}")
    plain, stable = states["plain"].counts, states["stable"].counts
    print(
        f"warm cost of stability: {rows[3][1] / rows[1][1]:.1f}x wall, "
        f"{rows[3][2] / rows[1][2]:.1f}x CPU; best feasible {plain.max()}, best feasible and "
        f"stable {stable.max()}; stable <= feasible for every set: {bool((stable <= plain).all())}"
    )
    print(f"load average {os.getloadavg()[0]:.2f} at end")


if __name__ == "__main__":
    main()
