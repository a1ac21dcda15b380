"""Errors raised by parallelgrasp; every one derives from :class:`ParallelGraspError`."""

from __future__ import annotations

from collections.abc import Sequence


class ParallelGraspError(Exception):
    """Base class of every error the toolkit raises on purpose."""


class UnknownParameter(ParallelGraspError):
    """A xacro parameter or design parameter name that the model does not declare."""

    def __init__(self, name: str, known: Sequence[str]) -> None:
        self.name = name
        self.known = tuple(known)
        super().__init__(f"unknown parameter {name!r}; known parameters: {', '.join(self.known)}")


class InvalidParameter(ParallelGraspError):
    """A parameter value that is not a number or is physically impossible."""

    def __init__(self, name: str, value: object, reason: str) -> None:
        self.name = name
        self.value = value
        self.reason = reason
        super().__init__(f"invalid value {value!r} for {name}: {reason}")


class InvalidInput(ParallelGraspError):
    """An array or option of the wrong shape, non-finite, or otherwise unusable."""

    def __init__(self, name: str, detail: str) -> None:
        self.name = name
        self.detail = detail
        super().__init__(f"{name}: {detail}")


class ModelError(ParallelGraspError):
    """A model file that is missing, malformed, or not a hand this toolkit understands."""

    def __init__(self, path: str, detail: str) -> None:
        self.path = path
        self.detail = detail
        super().__init__(f"model {path}: {detail}")


class UnreachablePose(ParallelGraspError):
    """An object pose outside the kinematic workspace, naming the fingers that fail."""

    def __init__(self, fingers: Sequence[str], detail: str) -> None:
        self.fingers = tuple(fingers)
        self.detail = detail
        super().__init__(f"pose outside the kinematic workspace: {detail}")


class UnreadableFile(ParallelGraspError):
    """A file that cannot be read as text: missing, a folder, not UTF-8, or too large."""

    def __init__(self, path: str, detail: str) -> None:
        self.path = path
        self.detail = detail
        super().__init__(f"{path}: {detail}")


class SolverFailure(ParallelGraspError):
    """A numerical solver that did not reach its tolerance, with where and what to change."""

    def __init__(self, solver: str, time: float, iterations: int, detail: str) -> None:
        self.solver = solver
        self.time = time
        self.iterations = iterations
        self.detail = detail
        super().__init__(
            f"{solver} did not converge at t = {time:.6g} after {iterations} iterations: {detail}"
        )
