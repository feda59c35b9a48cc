"""Every localizer of the registry handles the same feed sequence with the same online API."""

from __future__ import annotations

import math

import numpy as np
import pytest
from synthetic_drives import SensorErrors, make_drive

from localizer import (
    LOCALIZER_DESCRIPTIONS,
    LOCALIZERS,
    ArcLengthLocalizer,
    Estimate,
    LocalizerConfig,
    OnlineLocalizer,
    TangentPlane,
    make_localizer,
)

R = 15.0
PIECES = [(100.0, 0.0), (math.pi / 2 * R, 1.0 / R), (60.0, 0.0)]
ATTRIBUTES = (
    "t",
    "phase",
    "dr_x",
    "dr_y",
    "mm_x",
    "mm_y",
    "end_of_map",
    "reference_lat",
    "reference_lon",
    "tangent_plane",
    "map_xy",
)


@pytest.fixture(scope="module")
def drive():
    """An L lane driven past its end, with sensor errors, GPS lost 40 m before the turn."""
    lane = make_drive(PIECES, speed_mps=10.0, outage_at_m=60.0, end_m=1.0)
    run = make_drive(
        PIECES + [(100.0, 0.0)],
        speed_mps=10.0,
        outage_at_m=60.0,
        end_m=260.0,
        errors=SensorErrors(
            speed_scale=0.01, yaw_bias_dps=0.2, yaw_noise_dps=0.05, gps_noise_m=0.01
        ),
    )
    return lane, run


def test_registry_names_classes_and_descriptions() -> None:
    assert list(LOCALIZERS) == ["arc_length", "heading_profile", "projection", "branch", "hmm"]
    assert LOCALIZERS["arc_length"] is ArcLengthLocalizer
    assert set(LOCALIZER_DESCRIPTIONS) == set(LOCALIZERS)
    assert all(d and "\n" not in d for d in LOCALIZER_DESCRIPTIONS.values())
    with pytest.raises(ValueError, match="known: arc_length"):
        make_localizer("kalman", [40.0, 40.1], [-83.0, -83.0])


def test_every_localizer_runs_the_same_feeds(drive) -> None:
    lane, run = drive
    cfg = LocalizerConfig()
    locs = {name: make_localizer(name, lane.lane_lat, lane.lane_lon, cfg) for name in LOCALIZERS}
    for loc in locs.values():
        assert isinstance(loc, OnlineLocalizer)
        assert loc.phase == "waiting_for_gps" and math.isnan(loc.mm_x)
        assert loc.tangent_plane is None and loc.map_xy is None
    phases = {name: set() for name in locs}
    trace = {name: [] for name in locs}
    start = 0
    for end in run.step_ends:
        for item in run.feeds[start:end]:
            for loc in locs.values():
                loc.feed(item)
        start = end
        for name, loc in locs.items():
            phases[name].add(loc.phase)
            trace[name].append((loc.t, loc.dr_x, loc.dr_y, loc.mm_x, loc.mm_y))
    for name, loc in locs.items():
        for attribute in ATTRIBUTES:
            assert hasattr(loc, attribute), (name, attribute)
        assert phases[name] == {"waiting_for_gps", "gps", "outage"}
        assert loc.end_of_map, name
        assert isinstance(loc.tangent_plane, TangentPlane)
        assert loc.map_xy.shape[1] == 2
        estimate = loc.estimate()
        assert isinstance(estimate, Estimate) and estimate.end_of_map
        assert math.isfinite(estimate.mm_lat) and math.isfinite(estimate.mm_lon)
        rows = np.array(trace[name])
        outage = rows[~np.isnan(rows[:, 3])]
        assert len(outage) > 1000 and np.all(np.isfinite(outage))
    # Same outage detection, initialization and dead reckoning everywhere.
    reference = locs["arc_length"]
    for name, loc in locs.items():
        assert (loc.reference_lat, loc.reference_lon) == (
            reference.reference_lat,
            reference.reference_lon,
        )
        assert loc.outage_detected_t == reference.outage_detected_t
        np.testing.assert_array_equal(
            np.array(trace[name])[:, :3], np.array(trace["arc_length"])[:, :3]
        )


def test_fixes_after_the_outage_and_bad_frames_are_handled_alike(drive) -> None:
    lane, run = drive
    for name in LOCALIZERS:
        loc = make_localizer(name, lane.lane_lat, lane.lane_lon)
        for item in run.feeds[: len(run.feeds) // 2]:
            loc.feed(item)
        assert loc.phase == "outage"
        before = (loc.mm_x, loc.mm_y)
        loc.feed_gps(loc.t + 0.05, lane.lane_lat[0], lane.lane_lon[0], True)
        loc.feed_can(loc.t - 1.0, "yaw_rate_dps", 0.0)  # older: ignored
        loc.feed_can(loc.t, "yaw_rate_dps", math.nan)  # invalid: ignored
        assert (loc.mm_x, loc.mm_y) == before
        assert loc.fixes_after_outage_count == 1
        assert loc.out_of_order_count == 1 and loc.invalid_count == 1
