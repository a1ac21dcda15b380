"""Paths of the object between two grasps that stay in the feasible workspace.

:func:`plan_path` tries the straight path (p linear, R along the geodesic); where a step of it
fails, it searches a probabilistic roadmap in the six-dimensional pose space: feasible poses
sampled around the two ends, each joined to its nearest neighbours, edges checked lazily
(:mod:`.search`). :func:`plan_on_map` searches the graph of a workspace map instead: its
feasible grid poses, joined to their grid neighbours. Either search's path is then shortcut
(:func:`.search.shortcut`: a sub-path replaced by the straight edge between its ends where
every step of that edge is feasible) and cut into steps no longer than the step bound.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np

from ..errors import InvalidInput
from ..kinematics import as_batch, rotation_matrices
from ..model import HandModel
from ..workspace import WorkspaceResult
from .conditions import (
    Conditions,
    contact_radius,
    interpolate_poses,
    pose_distance,
    refuse_structure,
)
from .evaluate import ManipulationPath, evaluate_path, feasible_poses
from .forward import anchored_at
from .search import densify, edge_checker, lazy_shortest_path, polyline_length, shortcut

DEFAULT_STEPS = 100
DEFAULT_SAMPLES = 2000
NEIGHBOURS = 12
# The sampled box reaches this many contact radii past both ends (0.15 for the paper's hand,
# whose contact radius is 0.375; 13 mm for the TriFinger's 65 mm cube) ...
POSITION_MARGIN = 0.4
ANGLE_MARGIN = 0.35  # [rad] ... and the sampled Euler angles this far
PLANNERS = ("auto", "straight", "sampling")
# Before answering "no path" the roadmap is sampled again with ESCALATION times the samples
# (and a fresh seed) while the total stays within SAMPLE_BUDGET times the samples asked for:
# 2000, 8000 and 32000 samples by default (the last about 16 times the first's work).
ESCALATION = 4
SAMPLE_BUDGET = 21


def _ends(start: object, goal: object) -> tuple[np.ndarray, np.ndarray]:
    return as_batch(start, "from", (6,))[0], as_batch(goal, "to", (6,))[0]


def _bound(hand: HandModel, start, goal, steps: int, max_step: float | None) -> float:
    if int(steps) != steps or steps < 1:
        raise InvalidInput("steps", f"need an integer >= 1, got {steps}")
    if max_step is not None and not (np.isfinite(max_step) and max_step > 0):
        raise InvalidInput("max step", f"need a positive number, got {max_step}")
    length = float(pose_distance(hand, start, goal)[0])
    return float(max_step) if max_step is not None else length / int(steps)


def straight_path(
    hand: HandModel,
    start: object,
    goal: object,
    conditions: Conditions | None = None,
    steps: int = DEFAULT_STEPS,
) -> ManipulationPath:
    """The straight path in ``steps`` equal steps, evaluated (reached when every step holds).

    Args:
        hand: the hand.
        start: ``(6,)`` ``[px, py, pz, yaw, pitch, roll]``, palm frame [rad].
        goal: ``(6,)``, likewise.
        conditions: what the grasps are solved under (the defaults when omitted).
        steps: equal steps of the path.
    """
    start, goal = _ends(start, goal)
    hand = anchored_at(hand, start, (conditions or Conditions()).for_hand(hand))
    bound = _bound(hand, start, goal, steps, None)
    poses = interpolate_poses(start, goal, np.linspace(0.0, 1.0, int(steps) + 1))
    return evaluate_path(hand, poses, conditions, planner="straight", step_bound=bound)


def describe_block(
    path: ManipulationPath, searched: str | None = None, what: str = "the straight path"
) -> str:
    """The message naming where a path that does not reach is blocked.

    Args:
        path: the evaluated path.
        searched: what a search around it tried, appended.
        what: the path's name in the message.
    """
    first = path.first_failure
    if first is None:
        return "every step is feasible"
    reasons = "; ".join(path.reasons[first]) or "not feasible"
    if first == 0:
        return f"the start pose is not feasible: {reasons}"
    if not path.feasible[-1] and path.count > 1:
        last = "; ".join(path.reasons[-1]) or "not feasible"
        return f"the goal pose is not feasible: {last}"
    kinds = ", ".join(path.blocking_kinds())
    text = (
        f"{what} leaves the feasible workspace at step {first} of {path.count - 1}: {reasons} "
        f"(blocking regions met along it: {kinds})"
    )
    return text + (f"; {searched}" if searched else "")


def sample_poses(
    hand: HandModel, start: np.ndarray, goal: np.ndarray, count: int, rng: np.random.Generator
) -> np.ndarray:
    """``(count, 6)`` poses uniform in the box around both ends (positions and Euler angles).

    The box reaches :data:`POSITION_MARGIN` contact radii (:func:`.conditions.contact_radius`)
    and :data:`ANGLE_MARGIN` past the ends: the hand's own scale, whatever its length unit.
    """
    margin = np.r_[[POSITION_MARGIN * contact_radius(hand)] * 3, [ANGLE_MARGIN] * 3]
    low = np.minimum(start, goal) - margin
    high = np.maximum(start, goal) + margin
    return rng.uniform(low, high, (count, 6))


def _embedding(hand: HandModel, poses: np.ndarray) -> np.ndarray:
    """Points whose Euclidean distance is near :func:`pose_distance` (for neighbour queries).

    ``|R1 - R2|_F = 2 sqrt(2) sin(theta / 2)``: rho R / sqrt(2) adds about rho theta.
    """
    rotations = rotation_matrices(poses[:, 3], poses[:, 4], poses[:, 5])
    scaled = contact_radius(hand) / np.sqrt(2.0) * rotations.reshape(len(poses), 9)
    return np.hstack([poses[:, :3], scaled])


def roadmap_path(
    hand: HandModel,
    start: np.ndarray,
    goal: np.ndarray,
    conditions: Conditions,
    step_bound: float,
    samples: int,
    seed: int,
) -> tuple[np.ndarray | None, int]:
    """A feasible polyline ``(k, 6)`` from start to goal through sampled grasps, or None.

    Returns:
        The polyline's poses (its edges checked at ``step_bound``) and the number of feasible
        samples the roadmap had.
    """
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(seed)
    candidates = sample_poses(hand, start, goal, samples, rng)
    nodes = np.vstack([start, goal, candidates[feasible_poses(hand, candidates, conditions)]])
    tree = cKDTree(_embedding(hand, nodes))
    k = min(NEIGHBOURS + 1, len(nodes))
    _, near = tree.query(_embedding(hand, nodes), k=k)
    pairs = {tuple(sorted((int(i), int(j)))) for i, row in enumerate(near) for j in row if i != j}
    pairs.add((0, 1))  # the straight edge, checked like any other
    edges = np.array(sorted(pairs))
    costs = pose_distance(hand, nodes[edges[:, 0]], nodes[edges[:, 1]])
    check = edge_checker(hand, nodes, conditions, step_bound)
    route = lazy_shortest_path(len(nodes), edges, costs, 0, 1, check)
    return (None if route is None else nodes[route]), len(nodes) - 2


def plan_path(
    hand: HandModel,
    start: object,
    goal: object,
    conditions: Conditions | None = None,
    *,
    steps: int = DEFAULT_STEPS,
    max_step: float | None = None,
    planner: str = "auto",
    samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    shortcut_path: bool = True,
) -> ManipulationPath:
    """A path of feasible grasps from ``start`` to ``goal`` ``(6,)``, or why there is none.

    Args:
        hand: the hand.
        start: ``(6,)`` ``[px, py, pz, yaw, pitch, roll]``, palm frame [rad].
        goal: ``(6,)``, likewise.
        conditions: what the grasps are solved under.
        steps: steps of the straight path.
        max_step: the step bound in :func:`.conditions.pose_distance` [model length]; the
            straight path's step (its length over ``steps``) when omitted. A searched path's
            edges are cut into steps no longer than it.
        planner: ``"straight"`` only, ``"sampling"`` (the roadmap even where the straight path
            holds) or ``"auto"`` (straight, the roadmap where it fails).
        samples: poses the roadmap samples.
        seed: its random seed.
        shortcut_path: shortcut the roadmap's path (:func:`.search.shortcut`); its length
            before is the path's ``raw_length``.

    Returns:
        The path; when it does not reach, the straight path with ``blocked_by`` naming the
        blocking region.
    """
    refuse_structure(hand, "manipulate")
    if planner not in PLANNERS:
        raise InvalidInput("planner", f"expected one of {', '.join(PLANNERS)}, got {planner!r}")
    if int(samples) != samples or samples < 1:
        raise InvalidInput("samples", f"need an integer >= 1, got {samples}")
    conditions = (conditions or Conditions()).for_hand(hand)
    start, goal = _ends(start, goal)
    hand = anchored_at(hand, start, conditions)  # pads: contacts fixed from the start's grasp
    bound = _bound(hand, start, goal, steps, max_step)
    fractions = np.linspace(0.0, 1.0, int(steps) + 1)
    if max_step is not None:  # the straight path in steps no longer than the bound
        fractions = np.linspace(0.0, 1.0, len(densify(hand, np.vstack([start, goal]), bound)))
    straight = evaluate_path(
        hand, interpolate_poses(start, goal, fractions), conditions, planner="straight",
        step_bound=bound,
    )  # fmt: skip
    if planner != "sampling" and straight.reached:
        return straight
    ends_fail = not (straight.feasible[0] and straight.feasible[-1])
    if planner == "straight" or ends_fail or bound == 0.0:
        return _blocked(straight, describe_block(straight))
    polyline, attempts = escalating_roadmap(hand, start, goal, conditions, bound, samples, seed)
    if polyline is None:
        return _no_way_round(straight, attempts)
    path = searched_path(hand, polyline, conditions, bound, "sampling", shortcut_path)
    return dataclasses.replace(path, search_attempts=attempts)


def _no_way_round(straight: ManipulationPath, attempts) -> ManipulationPath:
    """The blocked straight path, with every round of the search it tried named."""
    tried = ", ".join(f"{a['samples']} ({a['feasible']} feasible)" for a in attempts)
    searched = (
        f"the sampling search found no feasible way round with {tried} samples around "
        f"both ends (its budget: {SAMPLE_BUDGET} x --samples in all)"
    )
    blocked = _blocked(straight, describe_block(straight, searched))
    return dataclasses.replace(blocked, search_attempts=attempts)


def escalating_roadmap(
    hand: HandModel,
    start: np.ndarray,
    goal: np.ndarray,
    conditions: Conditions,
    step_bound: float,
    samples: int,
    seed: int,
) -> tuple[np.ndarray | None, tuple[dict[str, object], ...]]:
    """:func:`roadmap_path`, sampled again more densely until it joins the ends or the budget ends.

    Round i samples ``samples x ESCALATION^i`` poses with seed ``seed + i`` while the total
    stays within ``SAMPLE_BUDGET x samples``.

    Returns:
        The polyline (None when no round joined the ends) and, per round, ``samples``,
        ``seed`` and ``feasible`` (the feasible samples its roadmap had).
    """
    attempts, count, total, round_seed = [], int(samples), 0, int(seed)
    while total + count <= SAMPLE_BUDGET * samples:
        polyline, feasible = roadmap_path(
            hand, start, goal, conditions, step_bound, count, round_seed
        )
        attempts.append({"samples": count, "seed": round_seed, "feasible": feasible})
        if polyline is not None:
            return polyline, tuple(attempts)
        total += count
        count *= ESCALATION
        round_seed += 1
    return None, tuple(attempts)


def searched_path(
    hand: HandModel,
    polyline: np.ndarray,
    conditions: Conditions,
    step_bound: float,
    planner: str,
    shortcut_path: bool = True,
) -> ManipulationPath:
    """The evaluated path along a searched polyline ``(k, 6)``, shortcut first if asked.

    The polyline's edges were checked at ``step_bound``; shortcutting keeps only edges checked
    the same way, and both are cut into steps no longer than it (:func:`.search.densify`).
    Where the evaluation of the shortcut path finds a step that does not hold after all (its
    grasps are solved again, as a whole), the polyline as found is returned instead.
    ``raw_length`` is the searched polyline's length either way.
    """
    raw = densify(hand, polyline, step_bound)
    raw_length = polyline_length(hand, raw)
    if shortcut_path and len(polyline) > 2:
        smooth = shortcut(hand, polyline, conditions, step_bound)
        if len(smooth) < len(polyline):
            path = evaluate_path(hand, densify(hand, smooth, step_bound), conditions,
                                 planner=planner, step_bound=step_bound)  # fmt: skip
            if path.reached:
                return dataclasses.replace(path, raw_length=raw_length)
    path = evaluate_path(hand, raw, conditions, planner=planner, step_bound=step_bound)
    path = dataclasses.replace(path, raw_length=raw_length)
    return path if path.reached else _blocked(path, describe_block(path, what="the path"))


def _blocked(path: ManipulationPath, message: str) -> ManipulationPath:
    return dataclasses.replace(path, reached=False, blocked_by=message)


def map_conditions(result: WorkspaceResult) -> Conditions:
    """The conditions a workspace map was made under."""
    statics = result.statics
    return Conditions(
        design=result.design,
        load=result.load,
        actuation=statics.actuation.name,
        contact=statics.contact_model,
        torque_limit=statics.torque_limit,
        objective=statics.problem.objective,
        method=result.method,
        joint_limits=result.joint_limits,
    )


def map_graph(result: WorkspaceResult) -> tuple[np.ndarray, np.ndarray]:
    """The graph of a map: its feasible slice indices and the grid edges between them.

    Two feasible samples are joined when their grid indices differ by at most one along every
    axis (the 8 neighbours of the orientation slice, the 26 of the position slice).

    Returns:
        ``(V,)`` indices into the slice (its grid order) of the nodes and ``(E, 2)`` edges as
        node numbers (indices into the nodes).
    """
    shape = result.slice.grid_shape
    nodes = np.flatnonzero(result.feasible)
    number = np.full(result.slice.sample_count, -1)
    number[nodes] = np.arange(nodes.size)
    coords = np.stack(np.unravel_index(nodes, shape), axis=1)
    edges = []
    for offset in itertools.product((-1, 0, 1), repeat=len(shape)):
        if offset <= (0,) * len(shape):  # each undirected edge once, no self-loops
            continue
        other = coords + np.array(offset)
        inside = np.all((other >= 0) & (other < np.array(shape)), axis=1)
        ends = number[np.ravel_multi_index(other[inside].T, shape)]
        keep = ends >= 0
        edges.append(np.stack([np.flatnonzero(inside)[keep], ends[keep]], axis=1))
    return nodes, (np.concatenate(edges) if edges else np.zeros((0, 2), dtype=int))


def plan_on_map(
    hand: HandModel,
    result: WorkspaceResult,
    start: object,
    goal: object,
    max_step: float | None = None,
    shortcut_path: bool = True,
) -> ManipulationPath:
    """A path through the feasible grasps of a workspace map, from ``start`` to ``goal``.

    Each end is joined to its nearest feasible map pose (the straight edge between them
    checked at the step bound); in between the path runs over grid neighbours. Without
    ``max_step`` the search runs over the grid's own steps (the step bound is the longest
    grid edge), so a path is found whenever the two nearest poses are connected on the map's
    graph; with it, edges are cut into steps no longer than it and each cut edge is checked.
    The path found is then shortcut (:func:`searched_path`; its steps stay within the bound
    but are no longer all map poses); with ``shortcut_path=False`` and no ``max_step``
    every step is a map pose.

    Args:
        hand: the hand.
        result: the workspace map (its feasible poses and grid).
        start: ``(6,)`` ``[px, py, pz, yaw, pitch, roll]``, palm frame [rad].
        goal: ``(6,)``, likewise.
        max_step: the step bound in :func:`.conditions.pose_distance` [model length].
        shortcut_path: shortcut the path found.
    """
    refuse_structure(hand, "manipulate")
    start, goal = _ends(start, goal)
    conditions = map_conditions(result).for_hand(hand)
    hand = anchored_at(hand, start, conditions)  # the path evaluated with the pads anchored
    nodes, grid_edges = map_graph(result)
    if nodes.size == 0:
        raise InvalidInput("map", "the map has no feasible pose")
    poses = np.vstack([start, goal, result.slice.poses[nodes]])
    edges = np.vstack([grid_edges + 2, _attach(hand, poses, 0), _attach(hand, poses, 1)])
    costs = pose_distance(hand, poses[edges[:, 0]], poses[edges[:, 1]])
    grid_step = float(costs[: len(grid_edges)].max()) if len(grid_edges) else 0.0
    bound = grid_step if max_step is None else float(max_step)
    check = edge_checker(hand, poses, conditions, bound)
    checked = np.zeros(len(edges), dtype=bool)
    if max_step is None:
        checked[: len(grid_edges)] = True  # both ends feasible: a step of the map's own grid
    ends = evaluate_path(hand, np.vstack([start, goal]), conditions, planner="map")
    if not ends.feasible.all():
        return _blocked(ends, describe_block(ends))
    route = lazy_shortest_path(len(poses), edges, costs, 0, 1, check, checked)
    if route is None:
        return _blocked(
            ends, "the start and the goal are not connected on the map's graph of feasible grasps"
        )
    # grid edges are no longer than the bound without max_step: only the ends' edges are cut
    return searched_path(hand, poses[route], conditions, bound, "map", shortcut_path)


def _attach(hand: HandModel, poses: np.ndarray, end: int) -> np.ndarray:
    """Edges from pose ``end`` to its nearest map poses (``poses[2:]``), or to itself there."""
    distance = pose_distance(hand, np.repeat(poses[end][None], len(poses) - 2, 0), poses[2:])
    order = np.argsort(distance)
    # an end on the map is that map pose: the path then runs on the grid from its first step
    nearest = order[:1] + 2 if distance[order[0]] < 1e-12 else order[:NEIGHBOURS] + 2
    return np.stack([np.full(len(nearest), end), nearest], axis=1)
