"""DeadReckoner: zero-order-hold integration of CAN frames."""

import math

import numpy as np
import pytest

from localizer import (
    KPH_PER_MPS,
    STEERING_WHEEL_ANGLE,
    STEERING_WHEEL_RATE,
    VEHICLE_SPEED,
    YAW_RATE,
    DeadReckoner,
    advance_arc,
)

WHEELBASE = 2.675
RATIO = 15.5


def _drive_circle(dr: DeadReckoner, v: float, signal: str, value: float, seconds: float) -> None:
    """Feed constant speed and one heading signal at 100 Hz for ``seconds``."""
    steps = round(seconds * 100)
    for k in range(steps + 1):
        t = k * 0.01
        dr.feed(t, VEHICLE_SPEED, v * KPH_PER_MPS)
        dr.feed(t, signal, value)


def test_yaw_rate_circle_closes() -> None:
    v, radius = 10.0, 50.0
    period = 2 * math.pi * radius / v  # 31.4159 s
    dr = DeadReckoner()
    _drive_circle(dr, v, YAW_RATE, math.degrees(v / radius), period / 4)
    # Quarter circle (up to the 100 Hz grid) around the centre (0, 50).
    t_end = round(period / 4 * 100) * 0.01
    angle = v / radius * t_end
    assert dr.t == pytest.approx(t_end)
    assert dr.psi == pytest.approx(angle, abs=1e-12)
    assert dr.x == pytest.approx(radius * math.sin(angle), abs=1e-9)
    assert dr.y == pytest.approx(radius * (1 - math.cos(angle)), abs=1e-9)
    assert dr.distance_m == pytest.approx(v * t_end, abs=1e-9)


def test_full_circle_returns_to_the_start() -> None:
    v = 10.0
    dr = DeadReckoner()
    dr.feed(0.0, VEHICLE_SPEED, v * KPH_PER_MPS)
    dr.feed(0.0, YAW_RATE, math.degrees(2 * math.pi / 31.25))  # one turn in 31.25 s
    for k in range(1, 3126):
        dr.feed(k * 0.01, YAW_RATE, math.degrees(2 * math.pi / 31.25))
    assert math.hypot(dr.x, dr.y) < 1e-9
    assert dr.heading == pytest.approx(0.0, abs=1e-9) or dr.heading == pytest.approx(2 * math.pi)


def test_steering_heading_source_gives_the_same_circle() -> None:
    v, radius = 10.0, 50.0
    hand_wheel_deg = math.degrees(math.atan(WHEELBASE / radius)) * RATIO
    gyro = DeadReckoner()
    steer = DeadReckoner(wheelbase_m=WHEELBASE, steering_ratio=RATIO, heading_source="steering")
    _drive_circle(gyro, v, YAW_RATE, math.degrees(v / radius), 10.0)
    _drive_circle(steer, v, STEERING_WHEEL_ANGLE, hand_wheel_deg, 10.0)
    assert steer.heading_rate_rps == pytest.approx(v / radius, rel=1e-12)
    assert (steer.x, steer.y) == (pytest.approx(gyro.x, abs=1e-9), pytest.approx(gyro.y, abs=1e-9))
    assert math.hypot(steer.x, steer.y - radius) == pytest.approx(radius, abs=1e-9)


def test_value_applies_from_its_own_timestamp() -> None:
    dr = DeadReckoner(t0=0.0)
    dr.feed(1.0, VEHICLE_SPEED, 36.0)  # 10 m/s from t = 1 s; 0 m/s held before
    assert dr.x == 0.0
    dr.feed(3.0, VEHICLE_SPEED, 72.0)  # the 10 m/s applied over [1, 3]
    assert dr.x == pytest.approx(20.0)
    dr.feed(3.5, YAW_RATE, 0.0)  # 20 m/s over [3, 3.5]
    assert dr.x == pytest.approx(30.0)
    assert dr.distance_m == pytest.approx(30.0)


def test_equal_timestamp_only_updates_the_held_value() -> None:
    dr = DeadReckoner()
    dr.feed(1.0, VEHICLE_SPEED, 36.0)
    dr.feed(1.0, VEHICLE_SPEED, 72.0)
    dr.feed(2.0, YAW_RATE, 0.0)
    assert dr.x == pytest.approx(20.0)


def test_noise_free_frames_reproduce_advance_arc_bit_for_bit() -> None:
    # The simulator integrates truth with advance_arc under the same ZOH convention; bit
    # equality needs its step to be the difference of the frame timestamps.
    x = y = 0.0
    psi = 0.3
    dr = DeadReckoner(psi=psi)
    for k in range(500):
        v = 5.0 + 0.01 * k
        omega_deg = 20.0 * math.sin(0.05 * k)
        dr.feed(k * 0.01, VEHICLE_SPEED, v * KPH_PER_MPS)
        dr.feed(k * 0.01, YAW_RATE, omega_deg)
        dt = (k + 1) * 0.01 - k * 0.01
        x, y, psi = advance_arc(x, y, psi, dr.speed_mps, dr.heading_rate_rps, dt)
    dr.feed(500 * 0.01, YAW_RATE, 0.0)
    assert (dr.x, dr.y, dr.psi) == (x, y, psi)


def test_nan_and_out_of_order_frames_are_ignored_and_counted() -> None:
    dr = DeadReckoner()
    dr.feed(0.0, VEHICLE_SPEED, 36.0)
    assert dr.feed(1.0, VEHICLE_SPEED, float("nan")) is False
    assert dr.invalid_count == 1 and dr.t == 0.0 and dr.speed_mps == 10.0
    dr.feed(2.0, YAW_RATE, 0.0)
    assert dr.feed(1.5, VEHICLE_SPEED, 100.0) is False
    assert dr.out_of_order_count == 1 and dr.speed_mps == 10.0
    assert dr.feed(2.5, YAW_RATE, float("inf")) is False
    assert dr.feed(float("nan"), YAW_RATE, 1.0) is False
    assert dr.invalid_count == 3
    dr.feed(3.0, YAW_RATE, 0.0)
    assert dr.x == pytest.approx(30.0)


def test_units_converted_at_the_edge() -> None:
    dr = DeadReckoner(steering_ratio=RATIO)
    dr.feed(0.0, VEHICLE_SPEED, 90.0)
    dr.feed(0.0, YAW_RATE, 180.0)
    dr.feed(0.0, STEERING_WHEEL_ANGLE, 15.5)
    dr.feed(0.0, STEERING_WHEEL_RATE, -31.0)
    assert dr.speed_mps == pytest.approx(25.0)
    assert dr.yaw_rate_rps == pytest.approx(math.pi)
    assert dr.road_wheel_angle_rad == pytest.approx(math.radians(1.0))
    assert dr.road_wheel_rate_rps == pytest.approx(math.radians(-2.0))


def test_unknown_signal_raises() -> None:
    with pytest.raises(ValueError, match="unknown CAN signal"):
        DeadReckoner().feed(0.0, "wiper_speed", 1.0)


@pytest.mark.parametrize("heading_source", ["yaw_rate", "steering"])
def test_a_block_holds_the_road_wheel_angle_frame_by_frame(heading_source: str) -> None:
    """The block's held road-wheel angle after each frame is the per-frame dead reckoner's, to
    the bit (the branch matcher's steering residual reads it at the batch ends)."""
    from localizer.frame_block import dead_reckon_block
    from localizer.signals import SIGNAL_CODES

    rng = np.random.default_rng(3)
    names = ["vehicle_speed_kph", "yaw_rate_dps", "steering_wheel_angle_deg"]
    picks = rng.integers(0, 3, 200)
    values = np.where(picks == 0, rng.uniform(0, 60, 200), rng.uniform(-90, 90, 200))
    times = 0.01 * np.arange(1, 201)
    frame_by_frame = DeadReckoner(heading_source=heading_source)
    held = []
    for t, k, v in zip(times, picks, values, strict=True):
        frame_by_frame.feed(float(t), names[k], float(v))
        held.append(frame_by_frame.road_wheel_angle_rad)
    start = DeadReckoner(heading_source=heading_source)
    codes = np.array([SIGNAL_CODES[names[k]] for k in picks])
    block = dead_reckon_block(start, times, codes, values)
    assert block.road_wheel_angles_rad[0] == start.road_wheel_angle_rad
    np.testing.assert_array_equal(block.road_wheel_angles_rad[1:], np.array(held))
    assert block.road_wheel_angle_rad == held[-1]
