"""The lane-keeping metrics against analytic answers, and the driver who steers from a believed
pose (:meth:`DynamicTruth.block`)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.outputs.lane_departure import lane_keeping_metrics, lateral_offsets
from sim.scenario.world_profile import DRIVER_ESTIMATES
from sim.world.dynamic_truth import DynamicTruth

L_SHAPE = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]])  # east, then north (a left turn)


def test_offsets_from_an_l_shaped_lane() -> None:
    x = np.array([50.0, 50.0, 101.5, 98.0, -10.0, 100.0])
    y = np.array([1.0, -2.0, 40.0, 60.0, 0.5, 130.0])
    offset, arc = lateral_offsets(L_SHAPE, x, y)
    # + left of the direction of travel: north of the first leg, west of the second
    np.testing.assert_allclose(offset, [1.0, -2.0, -1.5, 2.0, 0.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(arc, [50.0, 50.0, 140.0, 160.0, -10.0, 230.0], atol=1e-12)


def test_time_to_lane_departure_and_the_max_offset() -> None:
    t = np.arange(0.0, 10.0, 0.5)
    x = 5.0 * t
    y = 0.1 * t + 0.01  # drifting left at 0.1 m/s
    lanes = ((0.0, 30.0), (3.2, 3.5))  # lane starts [m], widths [m]
    m = lane_keeping_metrics(L_SHAPE, lanes[0], lanes[1], 1.8, t, x, y, outage_t0=1.0)
    assert m["max_lateral_offset_m"] == pytest.approx(0.96)
    # beyond 3.2/2 - 0.9 = 0.7 m before 30 m (t = 6 s; 0.56 m at 5.5 s), then beyond
    # 3.5/2 - 0.9 = 0.85 m: first at t = 8.5 s (0.86 m)
    assert m["time_to_lane_departure_s"] == pytest.approx(8.5 - 1.0)
    stays = lane_keeping_metrics(L_SHAPE, (0.0,), (3.5,), 1.8, t, x, 0.5 * np.sin(t), 0.0)
    assert stays["time_to_lane_departure_s"] == math.inf
    assert stays["max_lateral_offset_m"] == pytest.approx(np.max(np.abs(0.5 * np.sin(t))))


def test_the_driver_estimates_are_those_of_the_registry() -> None:
    from localizer import LOCALIZERS

    assert set(DRIVER_ESTIMATES) == {"dr", *LOCALIZERS}


def _straight_truth(y0: float = 0.0) -> DynamicTruth:
    xy = np.column_stack([np.arange(301.0), np.zeros(301)])
    truth = DynamicTruth(xy, np.arange(301.0), 10.0, start_pose=(10.0, y0, 0.0))
    truth.steer_estimate_along(xy)
    return truth


def test_a_driver_who_believes_it_is_on_its_line_drives_on() -> None:
    """Believed pose on the target: no steering, whatever the truth's offset (1 m here)."""
    truth = _straight_truth(y0=1.0)
    n = 200
    believed = (10.0 + 15.0 * 0.01 * np.arange(n), np.zeros(n), np.zeros(n))
    tr = truth.block(np.full(n + 1, 15.0), believed)
    assert np.all(tr.delta == 0.0)
    np.testing.assert_allclose(tr.y, 1.0, atol=1e-12)


def test_a_driver_who_believes_it_is_left_of_its_line_steers_right() -> None:
    truth = _straight_truth()
    n = 200
    believed = (10.0 + 15.0 * 0.01 * np.arange(n), np.full(n, 0.5), np.zeros(n))
    tr = truth.block(np.full(n + 1, 15.0), believed)
    assert tr.delta[-1] < 0.0 and tr.y[-1] < -0.1  # the truth goes where the belief sends it
    # NaN: no belief, the truth's own pose (it is on the line: it stays there)
    plain = _straight_truth().block(np.full(n + 1, 15.0),
                                    (np.full(n, np.nan), np.zeros(n), np.zeros(n)))
    np.testing.assert_allclose(plain.y, 0.0, atol=1e-12)
