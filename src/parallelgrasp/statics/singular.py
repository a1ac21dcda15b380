"""When a grasp is singular: one definition, applied by every solver.

The grasp problem's equilibrium equations are ``A [lambda; e] = b``
(:meth:`.problem.GraspProblem.equality_system`): ``A`` has ``6 + m`` rows (object and joint
equilibrium) and ``n q + a`` columns (contact wrench components and actuator efforts). A grasp
is **singular** when ``A`` does not have full row rank to working precision:

    cond_2(A) = sigma_max(A) / sigma_min(A) > SINGULAR_CONDITION   (or A is not finite),

``sigma_min`` the smallest of its ``6 + m`` singular values. Then some load or spring torque
has no equilibrium at all, and where ``A`` is square (the paper's hand: point contacts, three
joints a finger, six actuators) the efforts and contact wrenches it has are not unique. A
regular grasp has an equilibrium for every load; where ``A`` is square it is unique. This is a
property of the grasp, not of a solver: the square solver (eq. 6) and the conic solver decide
it on the same matrix with the same test, :func:`regular_rows`, and a grasp the square
method cannot solve accurately (a straightened finger, where ``J_k`` is nearly singular and
``J^T = G J_h^-T`` blows up, although ``A`` is well conditioned) is solved on ``A`` itself.

The number is in the model's units (``A`` mixes forces, moments and joint torques): 1e6 keeps
the equilibrium of a unit load to about 1e-10 in double precision (a solve leaves a residual
of about ``1e-16 cond(A)``).
"""

from __future__ import annotations

import numpy as np

SINGULAR_CONDITION = 1e6
# an upper bound of cond_2 this far below the threshold settles a row without an SVD (room for
# the rounding of the bound itself, far above its size here)
_CERTAIN = 1.0 - 1e-6


def regular_rows(matrix: np.ndarray, bound: np.ndarray, finite: np.ndarray) -> np.ndarray:
    """``(N,)`` cond_2(A) <= :data:`SINGULAR_CONDITION` for matrices ``(N, r, c)``, r <= c.

    Args:
        matrix: ``(N, r, c)`` the equilibrium matrices A.
        bound: ``(N,)`` an upper bound of each cond_2(A) (inf or NaN where none is known);
            the rows it does not settle are decided by an SVD.
        finite: ``(N,)`` A is finite (the others are singular).
    """
    regular = finite.copy()
    with np.errstate(invalid="ignore"):
        unsure = regular & ~(bound <= SINGULAR_CONDITION * _CERTAIN)
    if unsure.any():
        regular[unsure] = np.linalg.cond(matrix[unsure]) <= SINGULAR_CONDITION
    return regular


def settled(bound: np.ndarray) -> np.ndarray:
    """``(N,)`` the bound alone proves cond_2 <= :data:`SINGULAR_CONDITION` (no SVD needed)."""
    with np.errstate(invalid="ignore"):
        return bound <= SINGULAR_CONDITION * _CERTAIN
