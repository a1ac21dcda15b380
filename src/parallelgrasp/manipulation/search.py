"""Shortest feasible paths on a graph of grasps, with edges checked only when a path uses them.

Lazy search: Dijkstra on the graph whose unchecked edges are assumed free; the edges of the
path found are checked (their interior poses, at most one step bound apart, must be
feasible); failing ones are removed and the search repeats until a path checks out.
:func:`shortcut` then smooths the path found: a sub-path is replaced by the straight edge
between its ends wherever every pose of that edge is feasible.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..model import HandModel
from .conditions import Conditions, interpolate_poses, pose_distance
from .evaluate import feasible_poses

MAX_ROUNDS = 500
SHORTCUT_CHUNK = 8  # candidate edges of one batched feasibility check while shortcutting


def edge_poses(
    hand: HandModel, first: np.ndarray, second: np.ndarray, step_bound: float
) -> np.ndarray:
    """The interior poses ``(k, 6)`` of the straight edge between two poses ``(6,)``.

    Evenly spaced, at most ``step_bound`` apart in :func:`.conditions.pose_distance`.
    """
    length = float(pose_distance(hand, first, second)[0])
    # 1e-9: an edge as long as the bound (recomputed, rounded differently) stays one step
    pieces = max(1, int(np.ceil(length / step_bound - 1e-9))) if step_bound > 0 else 1
    return interpolate_poses(first, second, np.arange(1, pieces) / pieces)


def edge_checker(
    hand: HandModel, poses: np.ndarray, conditions: Conditions, step_bound: float
) -> Callable[[list[tuple[int, int]]], np.ndarray]:
    """A function telling which edges ``[(i, j), ...]`` have every interior pose feasible."""

    def check(edges: list[tuple[int, int]]) -> np.ndarray:
        interiors = [edge_poses(hand, poses[i], poses[j], step_bound) for i, j in edges]
        sizes = [len(points) for points in interiors]
        flat = np.concatenate(interiors) if sum(sizes) else np.zeros((0, 6))
        good = feasible_poses(hand, flat, conditions)
        ends = np.cumsum([0] + sizes)
        return np.array([good[a:b].all() for a, b in zip(ends[:-1], ends[1:], strict=True)])

    return check


def densify(hand: HandModel, poses: np.ndarray, step_bound: float) -> np.ndarray:
    """The polyline through poses ``(K, 6)`` with each edge cut into steps <= ``step_bound``."""
    parts = [poses[:1]]
    for first, second in zip(poses[:-1], poses[1:], strict=True):
        parts.append(edge_poses(hand, first, second, step_bound))
        parts.append(second[None])
    return np.concatenate(parts)


def lazy_shortest_path(
    count: int,
    edges: np.ndarray,
    costs: np.ndarray,
    source: int,
    target: int,
    check: Callable[[list[tuple[int, int]]], np.ndarray],
    checked: np.ndarray | None = None,
) -> list[int] | None:
    """Node indices from ``source`` to ``target`` over edges that pass ``check``, or None.

    Args:
        count: number of nodes.
        edges: ``(E, 2)`` undirected edges.
        costs: ``(E,)`` positive lengths.
        source: the first node.
        target: the last node.
        check: tells which of some edges are free.
        checked: ``(E,)`` edges already known to be free (never checked again).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    if source == target:
        return [source]
    alive = np.ones(len(edges), dtype=bool)
    known = np.zeros(len(edges), dtype=bool) if checked is None else checked.copy()
    index = {(int(a), int(b)): e for e, (a, b) in enumerate(edges)}
    index.update({(int(b), int(a)): e for e, (a, b) in enumerate(edges)})
    weights = np.maximum(costs, 1e-12)  # csgraph drops explicit zeros
    for _ in range(MAX_ROUNDS):
        rows, cols = edges[alive, 0], edges[alive, 1]
        graph = coo_matrix((weights[alive], (rows, cols)), shape=(count, count)).tocsr()
        _, predecessors = dijkstra(graph, directed=False, indices=source,
                                   return_predecessors=True)  # fmt: skip
        if predecessors[target] < 0:
            return None
        nodes = [target]
        while nodes[-1] != source:
            nodes.append(int(predecessors[nodes[-1]]))
        nodes.reverse()
        used = [index[(a, b)] for a, b in zip(nodes[:-1], nodes[1:], strict=True)]
        unknown = [e for e in used if not known[e]]
        if not unknown:
            return nodes
        good = check([tuple(int(v) for v in edges[e]) for e in unknown])
        for e, ok in zip(unknown, good, strict=True):
            known[e] = bool(ok)
            alive[e] = bool(ok)
    return None


def polyline_length(hand: HandModel, poses: np.ndarray) -> float:
    """The length of the polyline through poses ``(K, 6)`` in :func:`.conditions.pose_distance`."""
    if len(poses) < 2:
        return 0.0
    return float(pose_distance(hand, poses[:-1], poses[1:]).sum())


def shortcut(
    hand: HandModel,
    poses: np.ndarray,
    conditions: Conditions,
    step_bound: float,
    chunk: int = SHORTCUT_CHUNK,
) -> np.ndarray:
    """Shortcut a feasible polyline ``(K, 6)``: the polyline of some of its vertices ``(k, 6)``.

    Greedy, from the start: from each kept vertex, the farthest later vertex whose straight
    edge has every interior pose (at most ``step_bound`` apart, :func:`edge_poses`) feasible
    is kept next; the sub-path in between is replaced by that edge. Candidates are checked
    farthest first, ``chunk`` edges to one batched check; where none holds, the next vertex
    is kept (the polyline's own edge, feasible by assumption). The metric is a metric (the
    triangle inequality holds for ``|dp|`` and for the rotation angle), so the result is never
    longer than ``poses``; its ends are ``poses``' ends.

    Args:
        hand: the hand.
        poses: ``(K, 6)`` the polyline's vertices; its edges checked at ``step_bound`` already.
        conditions: resolved conditions of the grasps.
        step_bound: the step bound the edges are checked at [model length].
        chunk: candidate edges a batched check holds.
    """
    check = edge_checker(hand, poses, conditions, step_bound)
    kept = [0]
    last = len(poses) - 1
    while kept[-1] < last:
        anchor = kept[-1]
        following = anchor + 1
        candidates = list(range(last, anchor + 1, -1))  # farthest first, the next one excluded
        for begin in range(0, len(candidates), chunk):
            group = candidates[begin : begin + chunk]
            good = check([(anchor, j) for j in group])
            if good.any():
                following = group[int(np.argmax(good))]
                break
        kept.append(following)
    return poses[kept]
