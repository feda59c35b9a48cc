"""Dead reckoning of a block of CAN frames at once (numpy), equal to feeding them one by one.

:meth:`DeadReckoner.feed` takes one frame at a time in Python. Here a whole block is integrated
with array operations that repeat the per-frame arithmetic operation for operation:

* Acceptance (:func:`accepted_frames`) follows the order of checks in ``feed``: a frame older
  than the state is out of order, a NaN timestamp or a non-finite value is invalid; rejected
  frames do not advance time, so the state's time is the running maximum of the accepted ones.
* Zero-order hold: between consecutive accepted frames the inputs are the values held after the
  earlier one, i.e. each signal's last accepted value carried forward.
* The exact-arc step of ``feed`` (chord form, straight below ``STRAIGHT_LINE_DPSI_RAD``) per
  frame, and ψ, x, y and distance as cumulative sums with the initial state in front:
  ``np.cumsum`` adds sequentially, so it rounds exactly like the scalar loop. A step of zero
  duration adds zeros, which changes nothing.

Sums and products are IEEE-identical to the scalar code, hence so are the distance, ψ (yaw-rate
heading source) and the batch ends. ``np.sin``/``np.cos`` agreed bit for bit with ``math`` where
tested (glibc, AVX-512 numpy 2.4); elsewhere they may differ by an ulp. ``tan`` (steering heading
source) is taken from ``math``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from localizer.dead_reckoning import DeadReckoner
from localizer.kinematics import arc_chords
from localizer.signals import KPH_PER_MPS, RAD_PER_DEG, SIGNAL_CODES
from localizer.signals import STEERING_WHEEL_ANGLE as _ANGLE
from localizer.signals import STEERING_WHEEL_RATE as _RATE
from localizer.signals import VEHICLE_SPEED as _SPEED
from localizer.signals import YAW_RATE as _YAW

CODE_SPEED = SIGNAL_CODES[_SPEED]
CODE_ANGLE = SIGNAL_CODES[_ANGLE]
CODE_RATE = SIGNAL_CODES[_RATE]
CODE_YAW = SIGNAL_CODES[_YAW]

_N_SIGNALS = len(SIGNAL_CODES)
_INF = math.inf
_cumsum = np.add.accumulate  # np.cumsum without its Python wrapper
_accumulate = np.add.accumulate


class DrBlock(NamedTuple):
    """The dead reckoner's state over a block of accepted frames: arrays of length n + 1, entry 0
    the state before the block, entry k the state after the k-th accepted frame; then the values
    held after the block (SI units)."""

    x: np.ndarray
    """East [m]."""
    y: np.ndarray
    """North [m]."""
    psi: np.ndarray
    """Heading [rad], unwrapped."""
    distance_m: np.ndarray
    """Σ|v|·dt [m]."""
    speeds_mps: np.ndarray
    """Speed held [m/s]."""
    road_wheel_angles_rad: np.ndarray
    """Road-wheel angle held [rad]."""
    t: float
    """Time of the state after the block [s]."""
    speed_mps: float
    yaw_rate_rps: float
    road_wheel_angle_rad: float
    road_wheel_rate_rps: float
    heading_rate_rps: float

    def is_finite(self) -> bool:
        """True if the final state is finite (then every intermediate one is too: a NaN or an
        infinity, once in a cumulative sum, stays in it)."""
        return math.isfinite(self.x[-1] + self.y[-1] + self.psi[-1] + self.distance_m[-1])


def codes_are_valid(code: np.ndarray) -> bool:
    """True if every entry of the integer array ``code`` indexes :data:`ALL_SIGNALS`."""
    if len(code) == 0:
        return True
    # One pass: the OR of all codes. A negative code sets the sign bit, one
    # beyond the highest code a higher bit (exact when the number of signals is a power of 2).
    bits = int(np.bitwise_or.reduce(code))  # reduce: half the time of accumulate
    if 0 <= bits < _N_SIGNALS:
        return True
    if _N_SIGNALS & (_N_SIGNALS - 1) == 0:
        return False
    return int(code.min()) >= 0 and int(code.max()) < _N_SIGNALS


def accepted_frames(
    t: np.ndarray, value: np.ndarray, last_t: float
) -> tuple[np.ndarray, np.ndarray, int]:
    """Which frames :meth:`DeadReckoner.feed` would accept, given the state's time ``last_t``.

    :param t: frame times [s]. :param value: frame values (any unit). :param last_t: time of the
        state before the block [s] (the last accepted frame's).
    :return: (accepted mask, the state's time after each frame [s], out-of-order count). The
        invalid count is the rest: ``len(t) - accepted.sum() - out_of_order``.
    """
    finite = np.isfinite(value)
    # A frame with a valid value and a timestamp either advances the state's time or is older
    # than it (out of order, and then below the running maximum): either way the running
    # maximum over such frames is the state's time. fmax skips the NaNs.
    t_after = np.where(finite, t, np.nan)
    np.fmax.accumulate(t_after, out=t_after)
    np.fmax(t_after, last_t, out=t_after)
    before = np.empty_like(t_after)
    before[0] = last_t
    before[1:] = t_after[:-1]
    out_of_order = int(np.count_nonzero(t < before))
    accepted = np.greater_equal(t, before, out=finite, where=finite)
    return accepted, t_after, out_of_order


def held_values(mask: np.ndarray, values: np.ndarray, initial: float) -> np.ndarray:
    """Zero-order hold of one signal over n frames.

    :param mask: the frames of the signal, shape (n,). :param values: their values, in order
        (SI). :param initial: the value held before the block.
    :return: shape (n + 1,): entry 0 ``initial``, entry k the value held after frame k.
    """
    source = np.empty(len(values) + 1)
    source[0] = initial
    source[1:] = values
    index = np.empty(len(mask) + 1, dtype=np.intp)
    index[0] = 0
    _accumulate(mask, out=index[1:])
    return source[index]


def _last(code: np.ndarray, value: np.ndarray, signal: int) -> float | None:
    """The value of the signal's last frame, None if it has none."""
    is_signal = code == signal
    k = len(code) - 1 - int(is_signal[::-1].argmax())
    return float(value[k]) if is_signal[k] else None


def _held_inputs(
    dr: DeadReckoner, code: np.ndarray, value: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
    """The inputs of :func:`dead_reckon_block` in SI: the speed [m/s], the heading rate
    [rad/s] and the road-wheel angle [rad] held before and after each frame (n + 1 each), and
    the yaw rate [rad/s] and road-wheel rate [rad/s] held after the block."""
    n = len(code)
    ratio = dr.steering_ratio
    # Conversions to SI as in DeadReckoner.feed, operation for operation.
    is_speed = code == CODE_SPEED
    speed = held_values(is_speed, value[is_speed] / KPH_PER_MPS, dr.speed_mps)
    rate = _last(code, value, CODE_RATE)
    rate_rad = dr.road_wheel_rate_rps if rate is None else rate * RAD_PER_DEG / ratio
    if dr.heading_source == "steering":
        # ψ̇ = v·tan(δ)/l after every speed or angle frame; math.tan for the very same rounding.
        yaw = _last(code, value, CODE_YAW)
        yaw_rate = dr.yaw_rate_rps if yaw is None else yaw * RAD_PER_DEG
        is_angle = code == CODE_ANGLE
        angles = np.empty(int(np.count_nonzero(is_angle)) + 1)
        angles[0] = dr.road_wheel_angle_rad
        angles[1:] = value[is_angle] * RAD_PER_DEG / ratio
        tangents = np.array(list(map(math.tan, angles.tolist())))
        angle_index = np.empty(n + 1, dtype=np.intp)
        angle_index[0] = 0
        _accumulate(is_angle, out=angle_index[1:])
        held_angles = angles[angle_index]
        updates = is_speed | is_angle
        at = updates.nonzero()[0] + 1
        rates = speed[at] * tangents[angle_index[at]] / dr.wheelbase_m
        heading_rate = held_values(updates, rates, dr.heading_rate_rps)
    else:
        is_angle = code == CODE_ANGLE
        held_angles = held_values(is_angle, value[is_angle] * RAD_PER_DEG / ratio,
                                  dr.road_wheel_angle_rad)
        is_yaw = code == CODE_YAW
        heading_rate = held_values(is_yaw, value[is_yaw] * RAD_PER_DEG, dr.heading_rate_rps)
        yaw_rate = float(heading_rate[-1]) if np.count_nonzero(is_yaw) else dr.yaw_rate_rps
    return speed, heading_rate, held_angles, yaw_rate, rate_rad


def dead_reckon_block(
    dr: DeadReckoner,
    t: np.ndarray,
    code: np.ndarray,
    value: np.ndarray,
    dt: np.ndarray | None = None,
) -> DrBlock:
    """Integrate accepted frames from the state of ``dr`` (which is not modified).

    :param dr: the dead reckoner before the block.
    :param t: times [s], non-decreasing, >= ``dr.t``, at least one. :param code: signal codes
        (:data:`SIGNAL_CODES`), all valid. :param value: values in CAN units, all finite.
    :param dt: the steps ``t[0] - dr.t``, ``t[1] - t[0]``, … if already computed [s].
    :return: the states after each frame and the values held at the end.
    """
    n = len(t)
    speed, heading_rate, angles, yaw_rate, rate_rad = _held_inputs(dr, code, value)
    if dt is None:
        dt = np.empty(n)
        dt[0] = t[0] - dr.t
        np.subtract(t[1:], t[:-1], out=dt[1:])
    ds = speed[:-1] * dt
    dpsi = heading_rate[:-1] * dt
    half = 0.5 * dpsi
    chord = arc_chords(ds, dpsi, half)

    psi = np.empty(n + 1)
    psi[0] = dr.psi
    psi[1:] = dpsi
    _cumsum(psi, out=psi)
    mid = psi[:-1] + half
    x = np.empty(n + 1)
    x[0] = dr.x
    np.multiply(chord, np.cos(mid), out=x[1:])
    _cumsum(x, out=x)
    y = np.empty(n + 1)
    y[0] = dr.y
    np.sin(mid, out=mid)
    np.multiply(chord, mid, out=y[1:])
    _cumsum(y, out=y)
    distance = np.empty(n + 1)
    distance[0] = dr.distance_m
    np.abs(ds, out=distance[1:])
    _cumsum(distance, out=distance)
    t_last = float(t[-1])
    return DrBlock(
        x,
        y,
        psi,
        distance,
        speed,
        angles,
        t_last if t_last > dr.t else dr.t,
        float(speed[-1]),
        yaw_rate,
        float(angles[-1]),
        rate_rad,
        float(heading_rate[-1]),
    )


def apply_block(dr: DeadReckoner, block: DrBlock, out_of_order: int, invalid: int) -> None:
    """Set ``dr`` to the state after ``block`` and add the rejected frames to its counters."""
    dr.t = block.t
    dr.x = float(block.x[-1])
    dr.y = float(block.y[-1])
    dr.psi = float(block.psi[-1])
    dr.distance_m = float(block.distance_m[-1])
    dr.speed_mps = block.speed_mps
    dr.yaw_rate_rps = block.yaw_rate_rps
    dr.road_wheel_angle_rad = block.road_wheel_angle_rad
    dr.road_wheel_rate_rps = block.road_wheel_rate_rps
    dr.heading_rate_rps = block.heading_rate_rps
    dr.out_of_order_count += out_of_order
    dr.invalid_count += invalid


class AcceptedBlock(NamedTuple):
    """The frames of a block the dead reckoner accepts, integrated."""

    block: DrBlock | None
    """Their dead reckoning; None if no frame is accepted."""
    mask: np.ndarray | None
    """Which frames are accepted; None if all are."""
    t_after: np.ndarray | None
    """The state's time after each frame [s]; None if all are accepted (their times)."""
    t: np.ndarray
    """The accepted frames' times [s]."""
    code: np.ndarray
    """Their signal codes."""
    out_of_order: int
    """Frames rejected as older than the state."""
    invalid: int
    """Frames rejected for a NaN time or a non-finite value."""


def accept_block(
    dr: DeadReckoner, t: np.ndarray, code: np.ndarray, value: np.ndarray
) -> AcceptedBlock | None:
    """The frames of a block ``dr`` accepts (times [s], signal codes, values in CAN units),
    integrated from its state, which is not moved. None where the block must go through
    :meth:`DeadReckoner.feed` one by one: an infinite time, or a state that is not finite."""
    n = len(t)
    dt = np.empty(n)
    dt[0] = t[0] - dr.t
    np.subtract(t[1:], t[:-1], out=dt[1:])
    if np.count_nonzero(dt >= 0.0) == n and np.count_nonzero(np.isfinite(value)) == n:
        # The usual block: every frame accepted (times in order, values finite).
        block = dead_reckon_block(dr, t, code, value, dt)
        return AcceptedBlock(block, None, None, t, code, 0, 0) if block.is_finite() else None
    mask, t_after, out_of_order = accepted_frames(t, value, dr.t)
    if t_after[-1] == _INF:  # feed's dt = inf - inf is NaN: rare, leave it to feed
        return None
    index = mask.nonzero()[0]
    invalid = n - len(index) - out_of_order
    code_acc = code[index]
    if not len(index):
        return AcceptedBlock(None, mask, t_after, t[index], code_acc, out_of_order, invalid)
    t_acc = t[index]
    block = dead_reckon_block(dr, t_acc, code_acc, value[index])
    if not block.is_finite():
        return None
    return AcceptedBlock(block, mask, t_after, t_acc, code_acc, out_of_order, invalid)
