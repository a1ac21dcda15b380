"""Actuation choices: the model's transmissions (cables) or full actuation, torque limits.

With one actuator per object DoF the statics is the square solve of eq. (6)
(:func:`parallelgrasp.statics.solve_statics`). With more (a fully actuated hand, or an
underactuated hand with four or five fingers) the system of eq. (5) is redundant; we choose the
actuation that minimises the largest |actuation torque| subject to equilibrium, the exact
friction cones (second-order cones) and pull-only cables, a small conic program per grasp.
"""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput
from .kinematics import as_batch
from .model import HandModel
from .statics import (
    PAPER_LOAD,
    SINGULAR_CONDITION,
    Design,
    Load,
    StaticsResult,
    hand_design,
    solve_statics,
    spring_torques,
    tangent_frames,
)

ACTUATIONS = ("cable", "full")
# The conic program asks |F_perp| <= mu F_n - CONE_MARGIN [force]: its optimum lies on a cone's
# boundary only to the solver's accuracy (~1e-9), and the margin puts it inside the exact cone
# of eq. (8), F_n > 0 included (a finger at the apex, F = 0, has lost contact).
CONE_MARGIN = 1e-7


@dataclass(frozen=True)
class Actuation:
    """How actuator efforts e become joint torques, ``a_tau = C e``.

    Attributes:
        name: ``"cable"`` (the model's transmissions) or ``"full"`` (one motor a joint).
        coupling: ``(m, a)`` matrix C.
        pull_only: ``(a,)`` True for cables (effort >= 0).
        first_reduction: ``(a,)`` reduction of each actuator's first joint (its torque there
            is the reported actuation torque).
        owner: ``(a,)`` finger of each actuator.
        names: actuator names.
    """

    name: str
    coupling: np.ndarray
    pull_only: np.ndarray
    first_reduction: np.ndarray
    owner: np.ndarray
    names: tuple[str, ...]

    @property
    def count(self) -> int:
        """Number of actuators a."""
        return self.coupling.shape[1]


def hand_actuation(hand: HandModel, name: str = "cable", ratio: float | None = None) -> Actuation:
    """A hand's actuation: its transmissions (``"cable"``) or a motor a joint (``"full"``)."""
    s = hand.joints_per_finger
    if name == "cable":
        return Actuation(
            "cable",
            hand.coupling_matrix(ratio),
            np.array([a.is_cable for a in hand.actuators]),
            np.array([a.reductions[0] for a in hand.actuators]),
            np.array([a.joint_indices[0] // s for a in hand.actuators]),
            tuple(a.name for a in hand.actuators),
        )
    if name == "full":
        m = hand.joint_count
        return Actuation(
            "full",
            np.eye(m),
            np.zeros(m, dtype=bool),
            np.ones(m),
            np.arange(m) // s,
            tuple(f"{joint}_motor" for joint in hand.joint_names),
        )
    raise InvalidInput("actuation", f"expected one of {', '.join(ACTUATIONS)}, got {name!r}")


def check_torque_limit(torque_limit: float | None) -> float | None:
    """Validate ``--torque-limit``: positive and finite, or None for no limit."""
    if torque_limit is None:
        return None
    value = float(torque_limit)
    if not np.isfinite(value) or value <= 0:
        raise InvalidInput("torque limit", f"need a positive number, got {torque_limit}")
    return value


def solve_actuated(
    hand: HandModel,
    joint_angles: object,
    screws: np.ndarray,
    positions: object,
    contact_points: object,
    design: Design | None = None,
    load: Load = PAPER_LOAD,
    actuation: str = "cable",
    torque_limit: float | None = None,
    progress: bool = False,
) -> StaticsResult:
    """Statics under an actuation choice and an optional per-actuator torque limit.

    Square systems (the paper's hand with cables) use the unique solution of eq. (6); a
    configuration whose actuation exceeds the limit is not feasible. Redundant systems solve,
    per grasp, ``min max_i |tau_a,i|`` subject to ``J^T (C e + c_tau) + F_ext = 0``,
    ``|F_perp,k| <= mu F_n,k`` (second-order cones), ``e_i >= 0`` for cables and
    ``|tau_a,i| <= torque_limit``.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` grasp joint angles [rad].
        screws: ``(N, 6, m)`` J^T.
        positions: ``(N, 3)`` object positions, palm frame.
        contact_points: ``(N, n, 3)`` contact points, palm frame.
        design: springs, ratio and mu (the model's when omitted).
        load: the external wrench.
        actuation: ``"cable"`` or ``"full"``.
        torque_limit: per-actuator limit on |actuation torque|; None for none.
        progress: show a progress bar on stderr for the conic programs.

    Returns:
        A :class:`StaticsResult` (``det_ja`` is NaN where J_a^T is not square).
    """
    design = design or hand_design(hand)
    limit = check_torque_limit(torque_limit)
    chosen = hand_actuation(hand, actuation, design.ratio)
    if chosen.name == "cable" and chosen.count == 6:
        result = solve_statics(hand, joint_angles, screws, positions, contact_points, design, load)
        if limit is None:
            return result
        with np.errstate(invalid="ignore"):
            within = result.max_actuation_torque <= limit
        return dataclasses.replace(result, feasible=result.feasible & within)
    return _solve_redundant(
        hand, chosen, joint_angles, screws, positions, contact_points, design, load, limit, progress
    )


def _solve_redundant(
    hand: HandModel,
    actuation: Actuation,
    joint_angles: object,
    screws: np.ndarray,
    positions: object,
    contact_points: object,
    design: Design,
    load: Load,
    limit: float | None,
    progress: bool,
) -> StaticsResult:
    import clarabel
    import scipy.sparse as sparse

    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    positions = as_batch(positions, "position", (3,))
    contacts = as_batch(contact_points, "contact_points", (hand.finger_count, 3))
    batch, n, s = len(joint_angles), hand.finger_count, hand.joints_per_finger
    a = actuation.count
    screws = np.asarray(screws, dtype=float)
    finite = np.all(np.isfinite(screws), axis=(1, 2))
    screws_safe = np.where(np.isfinite(screws), screws, 0.0)
    ja = screws_safe @ actuation.coupling  # (N, 6, a)
    sigma = np.linalg.svd(ja, compute_uv=False)
    singular = ~finite | (sigma[:, 0] > SINGULAR_CONDITION * np.maximum(sigma[:, -1], 1e-300))

    external = load.about_palm(positions)
    springs = spring_torques(design, joint_angles)
    rhs = -external - np.einsum("nij,nj->ni", screws_safe, springs)
    inward = positions[:, None, :] - contacts
    normals = inward / np.linalg.norm(inward, axis=2, keepdims=True)
    tangent1, tangent2 = tangent_frames(normals)
    # F_k = sum_j tau_kj f_kj = G_k e + g_k with tau = C e + c_tau
    force_columns = screws_safe[:, :3, :].reshape(batch, 3, n, s)  # (N, 3, n, s)
    coupling = actuation.coupling.reshape(n, s, a)
    gain = np.einsum("nikj,kja->nkia", force_columns, coupling)  # (N, n, 3, a)
    offset = np.einsum("nikj,nkj->nki", force_columns, springs.reshape(batch, n, s))
    frames = np.stack([design.friction * normals, tangent1, tangent2], axis=2)  # (N, n, 3, 3)
    margin = np.tile([CONE_MARGIN, 0.0, 0.0], n)

    pulls = np.flatnonzero(actuation.pull_only)
    red = actuation.first_reduction
    box = np.vstack([np.c_[np.diag(red), -np.ones(a)], np.c_[-np.diag(red), -np.ones(a)]])
    sign_rows = np.zeros((pulls.size, a + 1))
    sign_rows[np.arange(pulls.size), pulls] = -1.0
    limit_rows = np.zeros((0 if limit is None else 1, a + 1))
    limit_rows[:, a] = 1.0
    nonnegative = 2 * a + pulls.size + len(limit_rows)
    cones = [clarabel.ZeroConeT(6), clarabel.NonnegativeConeT(nonnegative)]
    cones += [clarabel.SecondOrderConeT(3)] * n
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    objective = np.zeros(a + 1)
    objective[a] = 1.0
    quadratic = sparse.csc_matrix((a + 1, a + 1))
    fixed_b = np.r_[np.zeros(2 * a + pulls.size), [] if limit is None else [limit]]

    effort = np.full((batch, a), np.nan)
    solved = np.zeros(batch, dtype=bool)
    rows = np.flatnonzero(~singular)
    iterator = rows
    if progress and sys.stderr.isatty() and rows.size > 200:
        from tqdm import tqdm

        iterator = tqdm(rows, desc="min-max actuation", unit="grasp", file=sys.stderr)
    for i in iterator:
        conic = -np.einsum("krc,kca->kra", frames[i], gain[i]).reshape(3 * n, a)
        matrix = np.vstack(
            [np.c_[ja[i], np.zeros(6)], box, sign_rows, limit_rows, np.c_[conic, np.zeros(3 * n)]]
        )
        vector = np.r_[
            rhs[i], fixed_b, np.einsum("krc,kc->kr", frames[i], offset[i]).reshape(-1) - margin
        ]
        solution = clarabel.DefaultSolver(
            quadratic, objective, sparse.csc_matrix(matrix), vector, cones, settings
        ).solve()
        if solution.status == clarabel.SolverStatus.Solved:
            x = np.asarray(solution.x)[:a]
            # Polish onto the equality: the interior-point residual is ~1e-9, ours ~1e-15.
            x += np.linalg.lstsq(ja[i], rhs[i] - ja[i] @ x, rcond=None)[0]
            effort[i], solved[i] = x, True

    joint_torques = effort @ actuation.coupling.T + springs
    forces = np.einsum("nikj,nkj->nki", force_columns, joint_torques.reshape(batch, n, s))
    normal_forces = np.einsum("nki,nki->nk", normals, forces)
    tangential = np.linalg.norm(forces - normal_forces[..., None] * normals, axis=2)
    actuation_torques = effort * red
    with np.errstate(invalid="ignore"):
        pulling = (effort >= 0) | ~actuation.pull_only
        cable_positive = (
            np.stack([pulling[:, actuation.owner == k].all(axis=1) for k in range(n)], axis=1)
            & solved[:, None]
        )
        in_cone = (normal_forces > 0) & (tangential <= design.friction * normal_forces)
        within = (
            np.ones(batch, dtype=bool)
            if limit is None
            else (np.abs(actuation_torques).max(axis=1) <= limit * (1 + 1e-9))
        )
    feasible = solved & cable_positive.all(axis=1) & in_cone.all(axis=1) & within
    return StaticsResult(
        actuation_torques=actuation_torques,
        joint_torques=joint_torques,
        fingertip_forces=forces,
        contact_normals=normals,
        normal_forces=normal_forces,
        tangential_forces=tangential,
        cable_positive=cable_positive,
        in_friction_cone=in_cone & solved[:, None],
        feasible=feasible,
        singular=singular,
        det_ja=np.linalg.det(ja) if a == 6 else np.full(batch, np.nan),
        screws=screws,
        contact_points=contacts,
        external_wrench=external,
        friction=design.friction,
        load_point=load.point,
    )
