"""Options of the statics: actuation, contact, torque limits, springs, load, load box, method."""

from __future__ import annotations

import argparse

import numpy as np

from ...errors import InvalidInput
from ...files import parse_float
from ...kinematics import METHODS, resolve_method
from ...model import HandModel
from ...statics import (
    CONTACT_MODELS,
    DEFAULT_OBJECTIVE,
    LOAD_POINTS,
    OBJECTIVES,
    Design,
    Load,
    LoadBox,
    contact_model,
    hand_design,
    objective,
)
from .common import finite_float, friction_coefficient


def add_statics_arguments(parser: argparse.ArgumentParser) -> None:
    """Design overrides, the load, the computation path."""
    group = parser.add_argument_group("design (defaults: the model's values)")
    for j in range(1, SPRING_JOINTS + 1):
        group.add_argument(f"--K{j}", type=finite_float, help=f"stiffness of joint {j}")
    for j in range(1, SPRING_JOINTS + 1):
        group.add_argument(f"--delta{j}", type=finite_float, help=f"rest angle of joint {j} [rad]")
    group.add_argument(
        "--spring",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        help="a spring override by name (K<j> or delta<j>, joint j of every finger that has "
        "one), repeatable; a name the model has not is refused",
    )
    group.add_argument("--ratio", type=finite_float, help="cable transmission ratio r = r3 / r2")
    group.add_argument("--mu", type=friction_coefficient, help="friction coefficient")
    add_load_arguments(parser)
    parser.add_argument(
        "--actuation",
        choices=("cable", "full"),
        default="cable",
        help="cable: the model's transmissions (default); full: a motor a joint, the "
        "redundant actuation that minimises the largest |torque|",
    )
    parser.add_argument(
        "--torque-limit",
        type=_torque_limit,
        metavar="T|T1,...,Ta|none",
        help="limit on |actuation torque|: one for every actuator, or one an actuator "
        "(comma-separated, in the order of the actuators) (default: the model's, from its "
        "sidecar or URDF effort limits; none for the paper's hand)",
    )
    add_contact_arguments(parser)
    add_solver_arguments(parser)


def add_contact_arguments(parser: argparse.ArgumentParser) -> None:
    """``--contact`` and ``--torsional-friction``."""
    parser.add_argument(
        "--contact",
        choices=CONTACT_MODELS,
        help="point: the paper's hard finger (default, or the model's); soft: also a moment "
        "about the normal, |m_n| bounded by the elliptic cone "
        "sqrt(|f_t|^2 + (mu m_n / gamma)^2) <= mu f_n",
    )
    parser.add_argument(
        "--torsional-friction",
        type=finite_float,
        metavar="GAMMA",
        help="torsional friction coefficient of a soft contact, a length (needs --contact soft)",
    )


def add_objective_argument(parser: argparse.ArgumentParser) -> None:
    """``--objective``: which member of an indeterminate grasp's family the statics report."""
    parser.add_argument(
        "--objective",
        choices=OBJECTIVES,
        default=DEFAULT_OBJECTIVE.describe(),
        help="where the equations leave freedom (full actuation, soft fingers, 4+ fingers): "
        "min-torque, the smallest largest |actuation torque| (default); max-margin, the "
        "largest smallest friction margin within the torque limits (needs one); min-force, "
        "the smallest sum of squared normal forces. The same answer where the problem is "
        "square (docs/statics.md)",
    )


def _torque_limit(text: str) -> float | tuple[float, ...] | str:
    """``--torque-limit``: a number, numbers separated by commas, or ``none`` for no limit."""
    if text.strip().lower() == "none":
        return "none"
    parts = [part.strip() for part in text.split(",")]
    try:
        [parse_float(part) for part in parts]
    except ValueError as e:
        raise argparse.ArgumentTypeError(
            f"expected a number, numbers separated by commas, or none, got {text!r}"
        ) from e
    values = tuple(finite_float(part) for part in parts)
    return values[0] if len(values) == 1 else values


def statics_options(args: argparse.Namespace, hand: HandModel | None = None) -> dict[str, object]:
    """``actuation``, ``contact`` (a contact model), ``torque_limit`` and ``objective``.

    Where the flags give none: the hand's contact model and torque limit. ``objective`` (an
    :class:`~parallelgrasp.statics.Objective`) only for a command that offers ``--objective``.
    """
    contact = args.contact
    gamma = args.torsional_friction
    if contact is None:
        contact = hand.contact_model if hand is not None else "point"
        if contact == "soft" and gamma is None:
            gamma = hand.torsional_friction
    if gamma is not None and contact != "soft":
        raise InvalidInput("--torsional-friction", "applies to --contact soft only")
    if contact == "soft" and gamma is None:
        raise InvalidInput("--contact soft", "needs --torsional-friction GAMMA (a length)")
    options = {
        "actuation": args.actuation,
        "contact": contact_model(contact, gamma),
        "torque_limit": torque_limit_from_args(args, hand),
    }
    if getattr(args, "objective", None) is not None:
        options["objective"] = objective(args.objective)
    return options


def torque_limit_from_args(
    args: argparse.Namespace, hand: HandModel | None
) -> float | tuple[float, ...] | None:
    """``--torque-limit``, else the hand's; a per-actuator list checked against the actuators.

    Raises:
        InvalidInput: a list whose length is not the number of actuators of ``--actuation``.
    """
    limit = args.torque_limit
    given = limit is not None
    if limit is None:
        limit = hand.torque_limit if hand is not None else None
    if limit == "none" or limit is None:
        return None
    if isinstance(limit, tuple) and hand is not None:
        full = getattr(args, "actuation", "cable") == "full"
        count = hand.joint_count if full else len(hand.actuators)
        if len(limit) != count:
            if not given:
                raise InvalidInput(
                    "--torque-limit",
                    f"the model's limits are one an actuator of its transmission "
                    f"({len(limit)}); give --torque-limit for the {count} motors of "
                    "--actuation full",
                )
            raise InvalidInput(
                "--torque-limit",
                f"expected one number or {count} (one an actuator of --actuation "
                f"{args.actuation}), got {len(limit)}",
            )
    return limit


def add_load_arguments(parser: argparse.ArgumentParser) -> None:
    """``--load`` and ``--load-point``."""
    parser.add_argument(
        "--load",
        nargs=6,
        type=finite_float,
        metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"),
        help="external wrench on the object (default: the object's weight from the model's "
        "sidecar; the paper's 0 0 -1 0 0 0)",
    )
    parser.add_argument(
        "--load-point",
        choices=LOAD_POINTS,
        default="object",
        help="object: force at the object centre (gravity, default); "
        "palm: moment about the palm origin (the paper's literal reading)",
    )
    parser.add_argument(
        "--load-box",
        nargs=6,
        type=finite_float,
        metavar=("HFX", "HFY", "HFZ", "HMX", "HMY", "HMZ"),
        help="half-widths of a box of loads around --load (in its --load-point reading): "
        "feasible means feasible for every load of the box (default: the load alone)",
    )


def add_solver_arguments(parser: argparse.ArgumentParser) -> None:
    """``--method`` and ``--joint-limits``."""
    parser.add_argument(
        "--method",
        choices=METHODS,
        default="auto",
        help="closed form (eqs. 9-12) or Pinocchio (numeric IK, frame Jacobians); "
        "auto: closed form where the model has one",
    )
    parser.add_argument(
        "--joint-limits",
        choices=("model", "ignore"),
        default="model",
        help="ignore: the paper's kinematic workspace, every real IK solution",
    )


SPRING_JOINTS = 4  # --K<j>/--delta<j> flags for j up to this (a sidecar finger has 2 to 4)
DESIGN_FLAGS = tuple(f"K{j}" for j in range(1, SPRING_JOINTS + 1)) + tuple(
    f"delta{j}" for j in range(1, SPRING_JOINTS + 1)
)


def design_overrides_from_args(args: argparse.Namespace) -> dict[str, float | None]:
    """The design flags and ``--spring`` as :func:`~parallelgrasp.statics.hand_design` overrides.

    None: unset. A name the model has not is refused by ``hand_design``.

    Raises:
        InvalidInput: a ``--spring`` item that is not NAME=VALUE, or a name given twice.
    """
    overrides = {name: getattr(args, name, None) for name in DESIGN_FLAGS}
    for item in getattr(args, "spring", None) or []:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise InvalidInput("--spring", f"expected NAME=VALUE, got {item!r}")
        if overrides.get(name) is not None:
            raise InvalidInput("--spring", f"{name} given twice")
        try:
            overrides[name] = finite_float(text.strip())
        except argparse.ArgumentTypeError as e:
            raise InvalidInput("--spring", f"{name}: {e}") from None
    overrides.update(r=args.ratio, mu=args.mu)
    return overrides


def design_from_args(hand: HandModel, args: argparse.Namespace) -> Design:
    """The model's design with the command-line overrides (``--ratio`` only where it acts)."""
    check_ratio(hand, args)
    return hand_design(hand, design_overrides_from_args(args))


def check_ratio(hand: HandModel | None, args: argparse.Namespace) -> None:
    """Refuse ``--ratio`` where it changes nothing: no cable couples joints, or full actuation.

    Raises:
        InvalidInput: naming why the ratio has no effect.
    """
    if getattr(args, "ratio", None) is None or hand is None:
        return
    if getattr(args, "actuation", "cable") == "full":
        raise InvalidInput("--ratio", "--actuation full drives every joint: no cable ratio")
    if not any(len(actuator.joint_indices) > 1 for actuator in hand.actuators):
        raise InvalidInput(
            "--ratio", f"hand {hand.name!r} has no cable coupling joints (each actuator drives "
            "one joint): the ratio would change nothing"
        )  # fmt: skip


def load_from_args(args: argparse.Namespace, hand: HandModel | None = None) -> Load:
    """The external wrench of ``--load`` / ``--load-point``.

    Without ``--load``: the object's weight the hand declares, else the paper's ``0 0 -1 0 0 0``.
    """
    if args.load is None:
        return Load(model_load(hand).wrench, args.load_point)
    return Load(np.array(args.load, dtype=float), args.load_point)


def load_box_from_args(args: argparse.Namespace) -> LoadBox | None:
    """The box of ``--load-box``, None when it is not given."""
    if args.load_box is None:
        return None
    try:
        return LoadBox(np.array(args.load_box, dtype=float))
    except InvalidInput as e:
        raise InvalidInput("--load-box", e.detail) from e


def model_load(hand: HandModel | None) -> Load:
    """The object's weight the hand declares, at its centre; else the paper's unit load."""
    if hand is not None and hand.weight is not None:
        return Load(np.concatenate([hand.weight, np.zeros(3)]), "object")
    return Load(np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]), "object")


def method_from_args(hand: HandModel, args: argparse.Namespace) -> str:
    """``--method``, with ``auto`` resolved for this hand."""
    return resolve_method(hand, args.method)
