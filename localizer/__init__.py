"""arcloc localizer: kinematic dead reckoning from CAN corrected by arc-length map matching.

Pure Python (standard library, numpy, pyproj); it sees only what a real car offers: timestamped
CAN frames in CAN units, GPS fixes in lat/lon, and the lane centerline in lat/lon.

Localizers (:data:`LOCALIZERS`, same API): :class:`ArcLengthLocalizer` (the paper),
:class:`HeadingProfileLocalizer` (arc length + along-track fixes from the heading profile in
bends), :class:`ProjectionLocalizer` (classic point-to-curve matching), :class:`BranchLocalizer`
(multi-hypothesis arc length on a :class:`LaneGraph`: the route unknown), the peer
``HmmLocalizer`` (``localizer.hmm_localizer``, optional extra); plain dead reckoning is
the ``dr_x``/``dr_y`` each carries. Each is an :class:`OnlineLocalizer` (GNSS phase, outage
detection and initialization into an :class:`OutageStart`, dead reckoning, batches, blocks of
frames) running its own estimator (:mod:`localizer.estimator`): :class:`ArcLengthEstimator`,
:class:`HeadingProfileEstimator`, :class:`ProjectionEstimator`.

Online API — one localizer per drive::

    loc = ArcLengthLocalizer(lane_lat, lane_lon, LocalizerConfig(batch_size=10))
    loc.feed_gps(t, lat, lon, valid)          # GPS receiver output
    loc.feed_can(t, YAW_RATE, 3.2)            # one CAN frame, CAN units
    out = loc.feed_can_frames(ts, codes, vs)  # many frames at once (codes: SIGNAL_CODES),
                                              # same result; out: FrameEstimates per frame
    frames, fixes = loc.feed_block(ts, codes, vs, gps_at, gps_t, gps_lat, gps_lon, gps_valid)
                                              # frames and GPS outputs in one call; gps_at[j]:
                                              # frames arriving before output j; same result
                                              # as feeding them in that order; FrameEstimates
                                              # after each frame and after each output
    loc.mm_x, loc.mm_y, loc.dr_x, loc.dr_y    # plain attributes [m], NaN before the outage
    loc.estimate()                            # Estimate named tuple, incl. lat/lon

Conventions:

* Units SI inside; CAN units (km/h, deg, deg/s) converted on input. Frame: local ENU tangent
  plane at the last valid fix (x east, y north) [m]; heading ψ CCW from +x [rad], kept
  continuous while integrating, wrapped to [0, 2π) where read (``dr_heading``).
* Zero-order hold: each signal's latest value is held. A frame at t first integrates the held
  values from the last time to t (exact circular arc, :func:`advance_arc`), then stores its
  value, which therefore applies from its own timestamp on. Older frames (t < last time) and
  non-finite values are ignored and counted.
* Outage detection: the first invalid fix, or the first CAN frame more than ``gps_timeout_s``
  after the last valid fix. The DR then starts at the last valid fix (time and place) with ψ0
  from the last two fixes and replays the CAN frames received since. Fewer than 2 valid fixes
  raises :class:`LocalizationError`. Fixes after the outage began are ignored (no
  re-acquisition).
* Batches: ``batch_size`` frames of the clock signal (yaw rate by default) form a batch; its
  DR arc length moves the matched point along the lane (:class:`ArcLengthMatcher`). Between
  batch ends the matched estimate is the batch's start point plus the DR displacement since.
"""

from localizer.arc_length_localizer import ArcLengthEstimator, ArcLengthLocalizer
from localizer.arc_length_matcher import ArcLengthMatcher, circle_line_roots
from localizer.branch_estimator import BranchEstimator
from localizer.branch_localizer import BranchLocalizer
from localizer.config import BETWEEN_BATCHES_MODES, HEADING_SOURCES, ROUTE_MODES, LocalizerConfig
from localizer.dead_reckoning import DeadReckoner
from localizer.errors import LocalizationError
from localizer.estimate import Estimate, FrameEstimates
from localizer.heading_profile import MapHeadingProfile, MapTurn
from localizer.heading_profile_localizer import HeadingProfileEstimator, HeadingProfileLocalizer
from localizer.kinematics import advance_arc, wrap_heading, yaw_rate_from_steering
from localizer.lane_graph import LaneGraph
from localizer.online_localizer import (
    PHASE_GPS,
    PHASE_OUTAGE,
    PHASE_WAITING_FOR_GPS,
    OnlineLocalizer,
)
from localizer.outage_start import OutageStart
from localizer.projection_localizer import ProjectionEstimator, ProjectionLocalizer
from localizer.registry import LOCALIZER_DESCRIPTIONS, LOCALIZERS, make_localizer
from localizer.signals import (
    ALL_SIGNALS,
    KPH_PER_MPS,
    RAD_PER_DEG,
    SIGNAL_CODES,
    STEERING_WHEEL_ANGLE,
    STEERING_WHEEL_RATE,
    VEHICLE_SPEED,
    YAW_RATE,
    CanFrame,
    GpsFix,
)
from localizer.tangent_plane import TangentPlane
from localizer.turn_alignment import TurnFix, align_turn

__all__ = [
    "ALL_SIGNALS",
    "BETWEEN_BATCHES_MODES",
    "HEADING_SOURCES",
    "KPH_PER_MPS",
    "LOCALIZERS",
    "LOCALIZER_DESCRIPTIONS",
    "PHASE_GPS",
    "PHASE_OUTAGE",
    "PHASE_WAITING_FOR_GPS",
    "RAD_PER_DEG",
    "ROUTE_MODES",
    "SIGNAL_CODES",
    "STEERING_WHEEL_ANGLE",
    "STEERING_WHEEL_RATE",
    "VEHICLE_SPEED",
    "YAW_RATE",
    "ArcLengthEstimator",
    "ArcLengthLocalizer",
    "ArcLengthMatcher",
    "BranchEstimator",
    "BranchLocalizer",
    "CanFrame",
    "DeadReckoner",
    "Estimate",
    "FrameEstimates",
    "GpsFix",
    "HeadingProfileEstimator",
    "HeadingProfileLocalizer",
    "LaneGraph",
    "LocalizationError",
    "LocalizerConfig",
    "MapHeadingProfile",
    "MapTurn",
    "OnlineLocalizer",
    "OutageStart",
    "ProjectionEstimator",
    "ProjectionLocalizer",
    "TangentPlane",
    "TurnFix",
    "advance_arc",
    "align_turn",
    "circle_line_roots",
    "make_localizer",
    "wrap_heading",
    "yaw_rate_from_steering",
]
