"""The multi-hypothesis branch matcher on synthetic forks (analytic tracks, no simulator): it
follows the branch the car took, does not commit while the branches are alike, and on a known
route places exactly the paper's points."""

from __future__ import annotations

import math

import numpy as np
import pytest
from synthetic_drives import SensorErrors, make_drive, run_drive, track_xy

from localizer import ArcLengthLocalizer, LocalizerConfig
from localizer.branch_localizer import BranchLocalizer
from localizer.kinematics import advance_arc
from localizer.lane_graph import LaneGraph
from localizer.registry import make_localizer

APPROACH = [(120.0, 0.0)]
OUTAGE_AT_M = 80.0  # [m] last fix, 40 m before the fork
ERRORS = SensorErrors(speed_scale=0.005, yaw_bias_dps=0.05, yaw_noise_dps=0.05, gps_noise_m=0.02)


def fork_graph(drive, branches: dict[str, list[tuple[float, float]]]) -> LaneGraph:
    """The approach lane and one lane per branch (pieces from the approach's end), in lat/lon
    of the drive's world plane."""
    ids, lons, lats = ["approach"], [], []
    approach = track_xy(APPROACH)
    x, y, psi = approach[-1, 0], approach[-1, 1], 0.0
    for xy in [approach, *(track_xy(p, x, y, psi) for p in branches.values())]:
        lon, lat = drive.world.to_geodetic(xy[:, 0], xy[:, 1])
        lons.append(np.asarray(lon))
        lats.append(np.asarray(lat))
    ids += list(branches)
    succ = (tuple(range(1, len(ids))),) + ((),) * len(branches)
    return LaneGraph(tuple(ids), tuple(lons), tuple(lats), succ)


def branch_run(branches, taken: str, config: LocalizerConfig | None = None):
    truth = APPROACH + branches[taken]
    drive = make_drive(truth, speed_mps=10.0, outage_at_m=OUTAGE_AT_M, errors=ERRORS,
                       end_m=sum(p[0] for p in truth) - 5.0)
    graph = fork_graph(drive, branches)
    cfg = config or LocalizerConfig(route="unknown")
    loc = make_localizer("branch", drive.lane_lat[:2], drive.lane_lon[:2], cfg, graph)
    record = run_drive(loc, drive)
    return loc, record, drive


def log_after(loc, distance_m: float) -> dict:
    """The branch log's row at the first batch end past DR distance ``distance_m`` [m]."""
    cols = loc.branch_columns()
    k = int(np.searchsorted(cols["distance_m"], distance_m))
    return {name: col[k] for name, col in cols.items()}


def fork_distance_m() -> float:
    """DR distance at the fork (from the last fix) [m]."""
    return APPROACH[0][0] - OUTAGE_AT_M


@pytest.mark.parametrize("taken", ["left", "straight"])
def test_branches_that_differ_only_after_20_m_are_told_apart(taken: str) -> None:
    branches = {"straight": [(120.0, 0.0)], "left": [(20.0, 0.0), (40.0, 1 / 25.0),
                                                     (60.0, 0.0)]}
    loc, record, _drive = branch_run(branches, taken)
    fork = fork_distance_m()
    # while both branches are straight, it stays ambiguous
    for d in (fork + 2.0, fork + 10.0, fork + 18.0):
        assert log_after(loc, d)["committed_lane"] == ""
    # within 10 m of where they part, committed to the true one, for good
    cols = loc.branch_columns()
    after = cols["distance_m"] > fork + 20.0 + 10.0
    assert set(cols["committed_lane"][after]) == {taken}
    assert loc.best_lane == taken
    err = np.hypot(*(record.mm - record.truth)[~np.isnan(record.mm[:, 0])].T)
    assert err.max() < 1.0


GYRO_OFF = {"branch_heading_std_rad": 3.0, "branch_curvature_std": 10.0,
            "branch_lane_heading_std_deg": 90.0, "branch_lane_keeping_std_m": 100.0}
"""Settings under which the gyro's heading, curvature and the lane keeping tell nothing."""


@pytest.mark.parametrize("taken", ["left", "straight"])
def test_the_steering_alone_tells_the_branches_apart(taken: str) -> None:
    branches = {"straight": [(120.0, 0.0)], "left": [(20.0, 0.0), (40.0, 1 / 25.0),
                                                     (60.0, 0.0)]}
    loc, _record, _drive = branch_run(branches, taken,
                                      LocalizerConfig(route="unknown", **GYRO_OFF))
    assert loc.committed_lane == taken
    blind = LocalizerConfig(route="unknown", **GYRO_OFF, branch_steering_curvature_std=10.0)
    loc, _record, _drive = branch_run(branches, taken, blind)
    assert loc.committed_lane == ""  # without the steering: nothing to tell them by


def test_branches_alike_for_30_m_stay_ambiguous_and_the_best_is_still_on_the_road() -> None:
    branches = {"a": [(30.0, 0.0), (40.0, 1 / 30.0), (40.0, 0.0)],
                "b": [(30.0, 0.0), (40.0, -1 / 30.0), (40.0, 0.0)]}
    loc, _record, _drive = branch_run(branches, "b")
    fork = fork_distance_m()
    cols = loc.branch_columns()
    alike = (cols["distance_m"] > fork + 1.0) & (cols["distance_m"] < fork + 29.0)
    assert alike.any()
    assert set(cols["committed_lane"][alike]) == {""}  # the ambiguity is reported
    assert np.all(cols["margin"][alike] < loc.config.branch_commit_cost)
    assert loc.committed_lane == "b"


def test_a_known_route_places_the_papers_points_bit_for_bit() -> None:
    pieces = [(100.0, 0.0), (40.0, 1 / 25.0), (80.0, 0.0)]
    drive = make_drive(pieces, speed_mps=10.0, outage_at_m=60.0, errors=ERRORS)
    paper = run_drive(ArcLengthLocalizer(drive.lane_lat, drive.lane_lon), drive)
    branch = run_drive(BranchLocalizer(drive.lane_lat, drive.lane_lon), drive)
    np.testing.assert_array_equal(paper.mm, branch.mm)
    np.testing.assert_array_equal(paper.end_of_map, branch.end_of_map)


def test_route_unknown_runs_the_papers_localizer_on_the_graph() -> None:
    branches = {"straight": [(120.0, 0.0)], "right": [(10.0, 0.0), (30.0, -1 / 20.0),
                                                      (60.0, 0.0)]}
    truth = APPROACH + branches["right"]
    drive = make_drive(truth, speed_mps=8.0, outage_at_m=OUTAGE_AT_M, errors=ERRORS)
    graph = fork_graph(drive, branches)
    cfg = LocalizerConfig(route="unknown")
    loc = make_localizer("arc_length", drive.lane_lat[:2], drive.lane_lon[:2], cfg, graph)
    run_drive(loc, drive)
    assert loc.best_lane == "right" and loc.committed_lane == "right"
    with pytest.raises(ValueError, match="lane graph"):
        make_localizer("arc_length", drive.lane_lat, drive.lane_lon, cfg)


def test_route_must_be_known_or_unknown() -> None:
    with pytest.raises(ValueError, match="route: must be one of known, unknown; got 'maybe'"):
        LocalizerConfig(route="maybe")


def test_a_lane_change_on_a_two_lane_road_is_followed() -> None:
    """A car changing from the right lane to the left (3.5 m) over 40 m, 60 m into the outage."""
    width, length = 3.5, 200.0
    drive = make_drive([(length, 0.0)], speed_mps=12.0, outage_at_m=40.0, errors=ERRORS,
                       truth_pieces=lane_change_pieces(width, at_m=100.0, over_m=40.0,
                                                       total_m=length))
    right = track_xy([(length, 0.0)])
    left = right + [0.0, width]
    graph = two_lane_graph(drive, right, left)
    cfg = LocalizerConfig(route="unknown")
    loc = make_localizer("branch", drive.lane_lat, drive.lane_lon, cfg, graph)
    run_drive(loc, drive)
    cols = loc.branch_columns()
    before = cols["distance_m"] < 100.0 - 40.0 - 5.0
    assert set(cols["best_lane"][before]) == {"r"}
    after = cols["distance_m"] > 100.0 - 40.0 + 40.0 + 15.0
    assert set(cols["committed_lane"][after]) == {"l"}


@pytest.mark.parametrize("bias_dps", [0.3, -0.3])
def test_a_gyro_drift_through_a_turn_is_not_taken_for_a_lane_change(bias_dps: float) -> None:
    """Two lanes turning left together (90°, R 30 m / 33.5 m), the car on the right one with a
    gyro bias of three times the calibration residual's spread: the DR's heading error grows
    all the outage long, which the lateral filter learns as a bias, not as a lane change."""
    width, radius = 3.5, 30.0
    pieces = [(60.0, 0.0), (math.pi / 2 * radius, 1 / radius), (200.0, 0.0)]
    errors = SensorErrors(speed_scale=0.005, yaw_bias_dps=bias_dps, yaw_noise_dps=0.05,
                          gps_noise_m=0.02)
    drive = make_drive(pieces, speed_mps=12.0, outage_at_m=40.0, errors=errors,
                       end_m=sum(p[0] for p in pieces) - 5.0)
    right = track_xy(pieces)
    left = track_xy([(60.0, 0.0), (math.pi / 2 * (radius + width), 1 / (radius + width)),
                     (200.0, 0.0)], 0.0, width, 0.0)
    graph = two_lane_graph(drive, right, left)
    loc = make_localizer("branch", drive.lane_lat, drive.lane_lon,
                         LocalizerConfig(route="unknown"), graph)
    run_drive(loc, drive)
    cols = loc.branch_columns()
    assert set(cols["best_lane"]) == {"r"}
    assert cols["committed_lane"][-1] == "r"


def two_lane_graph(drive, right: np.ndarray, left: np.ndarray) -> LaneGraph:
    """Lanes "r" and "l" (the drive's world plane [m]), each the other's neighbour."""
    lanes = []
    for xy in (right, left):
        lon, lat = drive.world.to_geodetic(xy[:, 0], xy[:, 1])
        lanes.append((np.asarray(lon), np.asarray(lat)))
    return LaneGraph(("r", "l"), tuple(lo for lo, _ in lanes), tuple(la for _, la in lanes),
                     ((), ()), ((1,), (0,)))


def lane_change_pieces(width: float, at_m: float, over_m: float, total_m: float
                       ) -> list[tuple[float, float]]:
    """Pieces of a smooth lane change to the left by ``width`` [m]: two opposite arcs of equal
    length over ``over_m`` [m] from ``at_m``; straight otherwise."""
    half = over_m / 2.0
    # two arcs of curvature ±k and length half each: lateral shift = 2 (1 - cos(k half)) / k
    k = lateral_curvature(width, half)
    return [(at_m, 0.0), (half, k), (half, -k), (total_m - at_m - over_m, 0.0)]


def lateral_curvature(width: float, half: float) -> float:
    lo, hi = 1e-6, math.pi / half
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        x, y, psi = advance_arc(0.0, 0.0, 0.0, 1.0, mid, half)
        x, y, psi = advance_arc(x, y, psi, 1.0, -mid, half)
        lo, hi = (mid, hi) if y < width else (lo, mid)
    return 0.5 * (lo + hi)
