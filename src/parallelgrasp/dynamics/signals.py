"""What a simulated signal says: its frequency, or the rate at which it departs."""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInput


def _samples(times: object, signal: object) -> tuple[np.ndarray, np.ndarray]:
    times = np.asarray(times, dtype=float)
    signal = np.asarray(signal, dtype=float)
    if times.ndim != 1 or signal.shape != times.shape or len(times) < 3:
        raise InvalidInput("signal", "expected times and signal of the same shape (T,), T >= 3")
    if not (np.all(np.isfinite(times)) and np.all(np.isfinite(signal))):
        raise InvalidInput("signal", "contains NaN or infinite values")
    if np.any(np.diff(times) <= 0):
        raise InvalidInput("times", "not increasing")
    return times, signal


def measured_frequency(times: object, signal: object) -> float:
    """The angular frequency [rad per time unit] of a signal oscillating about zero.

    From its zero crossings, each placed by linear interpolation between the samples that
    bracket it: ``omega = pi (crossings - 1) / (last - first)``, half a period between
    crossings. Count whole half periods for the best estimate.

    Args:
        times: ``(T,)`` increasing sample times.
        signal: ``(T,)`` the samples (one coordinate, in the frame it was taken).

    Raises:
        InvalidInput: bad samples, or fewer than three zero crossings (no full period).
    """
    times, signal = _samples(times, signal)
    sign = np.signbit(signal)
    where = np.flatnonzero(sign[1:] != sign[:-1])
    if len(where) < 3:
        raise InvalidInput("signal", f"{len(where)} zero crossings: no full period to measure")
    before, after = signal[where], signal[where + 1]
    crossings = times[where] + (times[where + 1] - times[where]) * before / (before - after)
    return float(np.pi * (len(crossings) - 1) / (crossings[-1] - crossings[0]))


def growth_rate(times: object, signal: object) -> float:
    """The rate s [per time unit] of ``|signal| ~ A exp(s t)``: a least-squares line on log.

    Give it the samples where the departure dominates (a start at rest grows as
    ``cosh(s t)``, whose log is a line of slope s once ``s t`` is past about 2).

    Args:
        times: ``(T,)`` increasing sample times.
        signal: ``(T,)`` the samples, none zero (one coordinate, in the frame it was taken).

    Raises:
        InvalidInput: bad samples, or a zero sample.
    """
    times, signal = _samples(times, signal)
    size = np.abs(signal)
    if np.any(size == 0):
        raise InvalidInput("signal", "a zero sample has no logarithm")
    slope, _ = np.polyfit(times, np.log(size), 1)
    return float(slope)
