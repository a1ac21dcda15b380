"""Speed and memory of the design search (Sec. III.B) against a plain vectorised numpy path.

    PYTHONPATH=src python benchmarks/explore_speed.py [--slice orientation] [--baseline-sets 1500]
        [--torque-limit T]

The fast path is the grid search of ``parallelgrasp explore``: the default grid (248,430 sets)
over the default sample of the slice, once from a fresh process state (including loading
the compiled loop) and once warm. The baseline solves the 6 x 6 system once per
(configuration, parameter set), chunked, on a random subset of the sets; it must agree with
the fast path on every count of that subset. Peak memory is the process's resident size,
sampled every 5 ms during each part (it includes the interpreter, Pinocchio and the slice's
grasps, about 0.3 GiB before any search).
"""

from __future__ import annotations

import argparse
import os
import resource
import threading
import time

import numpy as np

from parallelgrasp import PAPER_LOAD, hand_design, load_hand, make_slice
from parallelgrasp.design import design_grid, design_space
from parallelgrasp.design.checkpoint import Checkpoint
from parallelgrasp.design.grid_search import search_grid
from parallelgrasp.design.sample import DEFAULT_STRIDE, sample_grasps
from parallelgrasp.statics import SINGULAR_CONDITION, hand_actuation
from parallelgrasp.workspace import reachable_grasps


def resident_bytes() -> int:
    """The process's resident set size now (Linux)."""
    with open("/proc/self/statm") as stream:
        return int(stream.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def measured(function):
    """Run ``function``; return its value, wall and CPU seconds and peak resident size."""
    peak = [resident_bytes()]
    running = threading.Event()
    running.set()

    def watch():
        while running.is_set():
            peak[0] = max(peak[0], resident_bytes())
            time.sleep(0.005)

    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    wall, cpu = time.perf_counter(), time.process_time()
    out = function()
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    running.clear()
    watcher.join()
    return out, wall, cpu, max(peak[0], resident_bytes())


def plain_counts(hand, sample, sets, load, friction, torque_limit=None, chunk_pairs=200_000):
    """Feasible counts of ``sets`` (P, 5) rows (K2, K3, delta2, delta3, r): one solve per pair."""
    n, s = hand.finger_count, hand.joints_per_finger
    theta, screws = sample.joint_angles, sample.screws
    batch = len(theta)
    external = load.about_palm(sample.positions)
    inward = sample.positions[:, None, :] - sample.contact_points
    normals = inward / np.linalg.norm(inward, axis=2, keepdims=True)
    cables = hand_actuation(hand).pull_only
    model = hand_design(hand)
    reductions = np.array([actuator.reductions[0] for actuator in hand.actuators])
    limit = np.inf if torque_limit is None else torque_limit
    counts = np.zeros(len(sets), dtype=np.int64)
    for ratio in np.unique(sets[:, 4]):
        coupling = hand.coupling_matrix(ratio)
        ja = screws @ coupling
        valid = np.linalg.cond(ja) <= SINGULAR_CONDITION
        rows = np.flatnonzero(sets[:, 4] == ratio)
        per_chunk = max(1, chunk_pairs // batch)
        for start in range(0, len(rows), per_chunk):
            chosen = rows[start : start + per_chunk]
            p = len(chosen)
            stiffness = np.tile(model.stiffness, (p, 1))
            rest = np.tile(model.rest_angles, (p, 1))
            for joint, (k_col, d_col) in ((1, (0, 2)), (2, (1, 3))):
                stiffness[:, joint::s] = sets[chosen, k_col][:, None]
                rest[:, joint::s] = sets[chosen, d_col][:, None]
            springs = -stiffness[:, None, :] * (theta[None] - rest[:, None, :])  # (p, N, m)
            rhs = -external[None] - (screws @ springs[..., None])[..., 0]  # (p, N, 6)
            matrices = np.broadcast_to(
                np.where(valid[:, None, None], ja, np.eye(6)), (p, *ja.shape)
            )
            effort = np.linalg.solve(matrices, rhs[..., None])[..., 0]  # one solve per pair
            torques = effort @ coupling.T + springs
            forces = (screws[:, :3, :] * torques[:, :, None, :]).reshape(p, batch, 3, n, s).sum(4)
            forces = forces.transpose(0, 1, 3, 2)  # (p, N, n, 3)
            normal = (forces * normals).sum(axis=3)
            tangential = np.linalg.norm(forces - normal[..., None] * normals, axis=3)
            feasible = (
                valid
                & (effort[..., cables] > 0).all(axis=2)
                & ((normal > 0) & (tangential <= friction * normal)).all(axis=2)
                & (np.abs(effort * reductions) <= limit).all(axis=2)
            )
            counts[chosen] = feasible.sum(axis=1)
    return counts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slice", choices=("orientation", "position"), default="orientation")
    parser.add_argument("--baseline-sets", type=int, default=1500)
    parser.add_argument("--torque-limit", type=float, help="per-actuator limit (default: none)")
    args = parser.parse_args()

    hand = load_hand()
    workspace_slice = make_slice(hand, args.slice)
    _, grasps = reachable_grasps(hand, workspace_slice.poses)
    sample = sample_grasps(hand, workspace_slice, grasps, "whole", DEFAULT_STRIDE)
    grid = design_grid(space=design_space(hand))
    evaluations = grid.parameter_sets * len(sample.indices)
    print(
        f"{args.slice} slice: {grid.parameter_sets:,} parameter sets x {len(sample.indices):,} "
        f"sampled grasps = {evaluations:,} evaluations; {os.cpu_count()} CPUs, "
        f"load average {os.getloadavg()[0]:.2f} at start; torque limit {args.torque_limit}"
    )

    def fresh():
        empty = Checkpoint(
            {},
            np.zeros(len(grid.values["r"]), bool),
            np.zeros(grid.shape, np.int64),
            np.zeros(grid.shape),
            0.0,
        )
        return search_grid(
            hand, sample, grid, hand.friction, PAPER_LOAD, empty, torque_limit=args.torque_limit
        )

    rows = []
    for label in ("fast path, first run (loads the compiled loop)", "fast path, warm"):
        state, wall, cpu, peak = measured(fresh)
        rows.append((label, evaluations, wall, cpu, peak))

    rng = np.random.default_rng(0)
    chosen = np.sort(rng.choice(grid.parameter_sets, args.baseline_sets, replace=False))
    index = np.array(np.unravel_index(chosen, grid.shape)).T
    names = ("K2", "K3", "delta2", "delta3", "r")
    sets = np.array([[grid.values[n][i] for n, i in zip(names, row, strict=True)] for row in index])
    counts, wall, cpu, peak = measured(
        lambda: plain_counts(hand, sample, sets, PAPER_LOAD, hand.friction, args.torque_limit)
    )
    baseline_evaluations = len(sets) * len(sample.indices)
    rows.append(("plain numpy, one solve per pair", baseline_evaluations, wall, cpu, peak))
    agree = np.array_equal(counts, state.counts[tuple(index.T)])

    print(
        f"{'':50s} {'evaluations':>13s} {'seconds':>8s} {'cpu s':>7s} {'eval/s':>10s} "
        f"{'peak RSS MiB':>13s}"
    )
    for label, count, wall, cpu, peak in rows:
        print(
            f"{label:50s} {count:13,d} {wall:8.2f} {cpu:7.2f} {count / wall:10.3g} "
            f"{peak / 2**20:13.0f}"
        )
    print(
        f"speed-up of the warm fast path over the plain path: "
        f"{(rows[1][1] / rows[1][2]) / (rows[2][1] / rows[2][2]):.0f}x"
    )
    print(f"plain and fast counts agree on the {len(sets)} sampled sets: {agree}")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**10
    print(f"process peak resident size {rss:.0f} MiB; load average {os.getloadavg()[0]:.2f} at end")


if __name__ == "__main__":
    main()
