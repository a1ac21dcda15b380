"""The kinematic and feasible workspace of a slice, and what it records of how it was made."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..statics import (
    Actuation,
    ContactModel,
    Design,
    Load,
    LoadBox,
    RobustFeasibility,
    StaticsResult,
)
from ..stiffness import GraspStability
from .grasps import Grasps
from .slices import WorkspaceSlice


@dataclass(frozen=True)
class WorkspaceResult:
    """Kinematic and feasible workspace of a slice.

    The ``(N,)`` arrays hold one value per pose of the slice, in its grid order; the ``(S,)``
    array holds indices into it.

    Attributes:
        slice: the pose grid.
        kinematic: ``(N,)`` the IK has a solution (kinematic workspace).
        feasible: ``(N,)`` a grasp in static equilibrium with pulling cables and every force in
            its friction cone (feasible workspace); with a load box, for every load of the box.
        singular: ``(N,)`` reachable but singular (det J_a^T ~ 0).
        max_actuation_torque: ``(N,)`` max |actuation torque|; NaN outside the kinematic set.
        grasps: the reachable grasps; ``statics`` their solution (rows follow ``grasps.indices``).
        design, load, method, joint_limits: what was used (the actuation, contact model and
            torque limit are the statics').
        seconds: wall time of the computation.
        robust: with a load box, which grasps hold every load of it (rows follow
            ``grasps.indices``); None for the nominal load only.
        nominal_feasible: ``(N,)`` feasible under the nominal load (``feasible`` without a box).
        stability: with actuator models, the stiffness and stability of the feasible grasps
            (rows follow ``stable_indices``); None when not asked.
        stable: ``(N,)`` feasible and stable (all False without ``stability``).
        stable_indices: ``(S,)`` slice indices of the rows of ``stability``.
    """

    slice: WorkspaceSlice
    kinematic: np.ndarray
    feasible: np.ndarray
    singular: np.ndarray
    max_actuation_torque: np.ndarray
    grasps: Grasps
    statics: StaticsResult
    design: Design
    load: Load
    method: str
    joint_limits: bool
    seconds: float
    robust: RobustFeasibility | None = None
    nominal_feasible: np.ndarray | None = None
    stability: GraspStability | None = None
    stable: np.ndarray | None = None
    stable_indices: np.ndarray | None = None

    @property
    def stable_count(self) -> int:
        """Poses feasible and stable (0 without a stability question)."""
        return 0 if self.stable is None else int(self.stable.sum())

    @property
    def stable_percent(self) -> float:
        """Stable and feasible / kinematic x 100."""
        return 100.0 * self.stable_count / self.kinematic_count if self.kinematic_count else 0.0

    @property
    def load_box(self) -> LoadBox | None:
        """The box of loads the feasible set holds, None for the nominal load only."""
        return None if self.robust is None else self.robust.box

    @property
    def actuation(self) -> Actuation:
        """The actuators, as the statics were solved."""
        return self.statics.actuation

    @property
    def torque_limit(self) -> float | None:
        """The per-actuator torque limit of the statics, None for none."""
        return self.statics.torque_limit

    @property
    def contact_model(self) -> ContactModel:
        """The contact model, as the statics were solved."""
        return self.statics.contact_model

    @property
    def kinematic_count(self) -> int:
        """Poses in the kinematic workspace."""
        return int(self.kinematic.sum())

    @property
    def feasible_count(self) -> int:
        """Poses in the feasible workspace."""
        return int(self.feasible.sum())

    @property
    def feasible_percent(self) -> float:
        """Feasible / kinematic x 100 (0 when the kinematic workspace is empty)."""
        return 100.0 * self.feasible_count / self.kinematic_count if self.kinematic_count else 0.0

    def parameters(self) -> dict[str, object]:
        """Every value the map used."""
        return {
            **self.design.describe(),
            "load": [float(v) for v in self.load.wrench],
            "load_point": self.load.point,
            "method": self.method,
            "joint_limits": "model" if self.joint_limits else "ignored (paper: real IK only)",
            "actuation": self.actuation.name,
            "torque_limit": self.torque_limit,
            "contact_model": self.contact_model.name,
            "torsional_friction": float(self.contact_model.torsional_friction),
            **self.contact_model.parameters(),
            "solver": self.statics.solver,
        }

    def summary(self) -> dict[str, object]:
        """The JSON summary of ``parallelgrasp workspace``."""
        torque = self.max_actuation_torque[self.feasible]
        return (
            {
                "slice": self.slice.name,
                "grid_shape": list(self.slice.grid_shape),
                "sample_count": self.slice.sample_count,
                "kinematic_count": self.kinematic_count,
                "feasible_count": self.feasible_count,
                "feasible_percent": self.feasible_percent,
                "singular_count": int(self.singular.sum()),
                "limit_blocked_count": int(self.statics.limit_blocks.sum()),
                "contact_model": self.contact_model.name,
                "actuation": self.actuation.name,
                "max_actuation_torque": {
                    "min": float(torque.min()) if torque.size else None,
                    "max": float(torque.max()) if torque.size else None,
                },
                "parameters": self.parameters(),
                "seconds": self.seconds,
            }
            | self._box_summary()
            | self._stability_summary()
        )

    def _stability_summary(self) -> dict[str, object]:
        if self.stability is None:
            return {}
        return {
            "actuator_model": list(self.stability.actuator_model),
            "length_scale": self.stability.length_scale,
            "stable_count": self.stable_count,
            "stable_percent": self.stable_percent,
        }

    def _box_summary(self) -> dict[str, object]:
        if self.robust is None:
            return {}
        nominal = int(self.nominal_feasible.sum())
        return {
            "load_box": {
                **self.robust.describe(self.load),
                "nominal_feasible_count": nominal,
                "nominal_feasible_percent": (
                    100.0 * nominal / self.kinematic_count if self.kinematic_count else 0.0
                ),
            }
        }
