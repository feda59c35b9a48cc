"""The online localizer of the paper: dead reckoning from CAN, corrected by arc-length map
matching once GPS is lost. One object for one drive.

Phases (``phase``):

* ``waiting_for_gps`` — fewer than 2 valid fixes so far.
* ``gps`` — valid fixes arrive; they are stored, CAN frames only update the held signal values
  (frames newer than the last fix are kept so the outage can replay them); no estimate.
* ``outage`` — begins on the first invalid fix, or on the first CAN frame more than
  ``gps_timeout_s`` after the last valid fix, whichever comes first. Initialization (paper
  II-A.1): origin and tangent plane at the last valid fix, ψ0 = atan2(Δy, Δx) of the last fix and
  the fix ``heading_fix_span`` before it, map → local frame, first matched point = projection of
  the origin onto the nearest segment. The DR starts at (0, 0, ψ0) at the time of the last valid
  fix and replays the CAN frames received since, so it covers the detection delay. Valid fixes
  arriving later are counted and ignored: re-acquisition is out of scope.

During the outage (paper II-A.2/3): a batch is ``batch_size`` frames of the clock signal. Inside
a batch the matched estimate is the batch's start point p_i plus the DR displacement since the
batch began (the DR re-initialized at p_i, same heading); at the batch's last frame its arc
length s_i (DR distance over the batch) moves p along the map (:class:`ArcLengthMatcher`) and the
estimate becomes p_{i+1}. Past the map's end the matched estimate is the last vertex plus the DR
displacement since the end was reached, and ``end_of_map`` is True.

Blocks of frames (:meth:`ArcLengthLocalizer.feed_can_frames`) give exactly what feeding them one
by one gives. Before the outage the arrays are only copied and folded into the held values when
needed; in the outage the dead reckoning is vectorized (:mod:`localizer.frame_block`) and only
the batch ends run in Python. :meth:`ArcLengthLocalizer.feed_block` takes the GPS outputs of the
block too (what the simulation hands over each second): before the outage the frames are stored
once and the fixes appended in a short loop, the GPS timeout checked at the outputs; in the
outage the frames go in one vectorized pass and the outputs are only counted.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence

import numpy as np

from localizer.arc_length_matcher import ArcLengthMatcher
from localizer.config import LocalizerConfig
from localizer.dead_reckoning import DeadReckoner
from localizer.errors import LocalizationError
from localizer.estimate import Estimate, FrameEstimates
from localizer.frame_block import (
    accepted_frames,
    apply_block,
    codes_are_valid,
    dead_reckon_block,
)
from localizer.kinematics import wrap_heading
from localizer.polyline import segment_heading
from localizer.signals import ALL_SIGNALS, SIGNAL_CODES, CanFrame, GpsFix
from localizer.tangent_plane import TangentPlane

PHASE_WAITING_FOR_GPS = "waiting_for_gps"
PHASE_GPS = "gps"
PHASE_OUTAGE = "outage"

MIN_HEADING_BASELINE_M = 1e-3
"""Fixes closer than this [m] carry no heading; older fixes (then the map) are used instead."""

_EXTRA_FIX_HISTORY = 64  # fixes kept beyond heading_fix_span, for the coincident-fix fallback
_NAN = math.nan
_INF = math.inf
_KNOWN_SIGNALS = frozenset(ALL_SIGNALS)
# GPS phase of feed_can_frames: stored frames are folded into the held values once this many
# have accumulated (bounded memory; ~10 s of the paper's frame rate).
_MAX_STORED_FRAMES = 4096
_N_SIGNALS = len(ALL_SIGNALS)
_EMPTY = np.empty(0)
_F64 = np.dtype(np.float64)
_new_tuple = tuple.__new__  # a NamedTuple without its Python-level __new__
# feed_can_frames falls back to a loop over feed_can for subclasses that override any of these.
_BLOCK_METHODS = (
    "feed_can",
    "feed_gps",
    "_feed_can_before_outage",
    "_begin_outage",
    "_close_batch",
    "_start_batch_at",
)


class ArcLengthLocalizer:
    """Online DR + arc-length map matching for one drive.

    :param lane_map_lat: lane centerline latitudes [deg], in travel order.
    :param lane_map_lon: lane centerline longitudes [deg], same length.
    :param config: parameters; defaults to :class:`LocalizerConfig()`.

    Plain attributes, read without allocation: ``t`` [s], ``phase``, ``dr_x``, ``dr_y``,
    ``mm_x``, ``mm_y`` [m] (NaN before the outage), ``end_of_map``, ``reference_lat``,
    ``reference_lon`` [deg] (the last valid fix, NaN before the outage), ``tangent_plane`` and
    ``map_xy`` (the map in the local frame [m], shape (n, 2); None before the outage).

    Also: ``matcher`` (:class:`ArcLengthMatcher`) and ``dead_reckoner`` (:class:`DeadReckoner`,
    the uncorrected DR; ``dr_heading`` wraps its heading), ``initial_heading_rad``,
    ``initial_heading_source`` (``gps_fixes`` or ``map``), ``last_fix_t``,
    ``outage_detected_t`` [s], ``batch_count``, and the counters ``out_of_order_count``,
    ``invalid_count`` (CAN frames ignored), ``ignored_fix_count`` (non-finite or not newer
    fixes before the outage), ``fixes_after_outage_count``.

    Frames come one at a time (:meth:`feed_can`) or as arrays (:meth:`feed_can_frames`,
    vectorized, same result), also together with the GPS outputs (:meth:`feed_block`); all
    can be mixed freely.
    """

    def __init__(
        self,
        lane_map_lat: Sequence[float],
        lane_map_lon: Sequence[float],
        config: LocalizerConfig | None = None,
    ) -> None:
        lat = np.array(lane_map_lat, dtype=float)
        lon = np.array(lane_map_lon, dtype=float)
        if lat.ndim != 1 or lat.shape != lon.shape or len(lat) < 2:
            raise ValueError("lane map: lat and lon must be 1-D of equal length >= 2")
        if not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon))):
            raise ValueError("lane map: coordinates must be finite")
        self.config = config if config is not None else LocalizerConfig()
        self._map_lat = lat
        self._map_lon = lon
        self._batch_size = self.config.batch_size
        self._clock_signal = self.config.batch_clock_signal
        # between_batches "along_map" and the matcher not past the map end.
        self._estimate_along_map = self.config.between_batches == "along_map"
        self._gps_timeout_s = self.config.gps_timeout_s

        # Public state.
        self.t = _NAN
        self.phase = PHASE_WAITING_FOR_GPS
        self.dr_x = _NAN
        self.dr_y = _NAN
        self.mm_x = _NAN
        self.mm_y = _NAN
        self.end_of_map = False
        self.reference_lat = _NAN
        self.reference_lon = _NAN
        self.tangent_plane: TangentPlane | None = None
        self.map_xy: np.ndarray | None = None
        self.matcher: ArcLengthMatcher | None = None
        self.dead_reckoner: DeadReckoner | None = None
        self.initial_heading_rad = _NAN
        self.initial_heading_source = ""  # "gps_fixes" or "map" once initialized
        self.outage_detected_t = _NAN
        self.last_fix_t = _NAN
        self.batch_count = 0
        self.fixes_after_outage_count = 0
        self.ignored_fix_count = 0  # before the outage: non-finite or not newer than the last

        # GPS phase: fix history, CAN values held at the last fix, frames received after it.
        self._fixes: deque[tuple[float, float, float]] = deque(
            maxlen=self.config.heading_fix_span + _EXTRA_FIX_HISTORY
        )
        # +inf while no fix has arrived: every frame is then folded into the held values and
        # the timeout cannot fire.
        self._last_fix_t = _INF
        self._last_can_t = -_INF
        self._held_at_fix: dict[str, float] = {}
        self._pending: list[tuple[float, str, float]] = []
        self._gps_phase_out_of_order = 0
        self._gps_phase_invalid = 0
        # feed_can_frames before the outage copies its frames here (in arrival order); they are
        # folded into the counters, held values and pending frames above when needed
        # (:meth:`_fold_stored_frames`). Buffers allocated on first use.
        self._stored_count = 0
        self._stored_t = self._stored_code = self._stored_value = _EMPTY
        cls = type(self)
        self._blocks_vectorized = all(
            getattr(cls, name) is getattr(ArcLengthLocalizer, name) for name in _BLOCK_METHODS
        )

        # Outage phase: batch bookkeeping.
        self._in_outage = False
        # p_i - (DR position when batch i began) [m]: the DR re-initialized at p_i is DR + offset.
        self._offset_x = _NAN
        self._offset_y = _NAN
        self._batch_d0 = 0.0  # DR distance when the current batch began [m]
        self._samples = 0  # clock-signal frames integrated in the current batch

    # ------------------------------------------------------------------ inputs

    def feed_can(self, t: float, signal: str, value: float) -> None:
        """One CAN frame: time [s], signal name (:data:`ALL_SIGNALS`), value in CAN units."""
        if not self._in_outage:
            self._feed_can_before_outage(t, signal, value)
            return
        dr = self.dead_reckoner
        t_before = self.t
        if not dr.feed(t, signal, value):
            return
        if signal == self._clock_signal:
            self._samples += 1
            if self._samples >= self._batch_size:
                self._close_batch()
                return
        if t != t_before:  # accepted and newer: the state moved, refresh the outputs
            self.t = t
            x = self.dr_x = dr.x
            y = self.dr_y = dr.y
            if self._estimate_along_map:
                self.mm_x, self.mm_y = self.matcher.lookahead(dr.distance_m - self._batch_d0)
            else:
                self.mm_x = x + self._offset_x
                self.mm_y = y + self._offset_y

    def feed_gps(self, t: float, lat: float, lon: float, valid: bool = True) -> None:
        """One GPS receiver output: time [s], latitude and longitude [deg], validity."""
        if self._in_outage:
            if valid:
                self.fixes_after_outage_count += 1
            return
        if not valid:
            self._begin_outage(t)
            return
        if not (math.isfinite(t) and math.isfinite(lat) and math.isfinite(lon)) or (
            self._fixes and t <= self._last_fix_t
        ):
            self.ignored_fix_count += 1
            return
        if self._stored_count and not self._fixes:
            # Frames before the first fix are held whatever their time: fold them now.
            self._fold_stored_frames()
        self._fixes.append((float(t), float(lat), float(lon)))
        self._last_fix_t = self.last_fix_t = float(t)
        if len(self._fixes) >= 2:
            self.phase = PHASE_GPS
        if not t <= self.t:
            self.t = float(t)
        if self._pending and self._pending[0][0] <= t:
            self._hold_pending_up_to(t)

    def _hold_pending_up_to(self, t_fix: float) -> None:
        """Pending frames up to the fix's time ``t_fix`` [s] become the values held at the fix
        (ZOH)."""
        pending = self._pending
        held = self._held_at_fix
        keep = 0
        while keep < len(pending) and pending[keep][0] <= t_fix:
            _t, name, value = pending[keep]
            held[name] = value
            keep += 1
        del pending[:keep]

    def feed_can_frames(self, t: np.ndarray, code: np.ndarray, value: np.ndarray) -> FrameEstimates:
        """Many CAN frames in arrival order: times [s], signal codes (index into
        :data:`ALL_SIGNALS`, see :data:`SIGNAL_CODES`), values in CAN units. Same effect and
        outputs as feeding them one by one with :meth:`feed_can`, but vectorized (numpy).

        :return: the attributes ``t``, ``dr_x``, ``dr_y``, ``mm_x``, ``mm_y``, ``end_of_map``
            right after each frame.
        :raises ValueError: for arrays that are not 1-D of equal length, and for an unknown
            signal code, where :meth:`feed_can` would raise for an unknown name (after the
            frames before it took effect).
        """
        t, code, value = _frame_arrays(t, code, value, "feed_can_frames")
        if not self._blocks_vectorized:
            return self._feed_frames_one_by_one(t, code, value)
        n = len(t)
        if n == 0:
            return self._no_frames()
        if self._in_outage:
            return self._feed_outage_frames(t, code, value, True)
        if not codes_are_valid(code):  # feed_can raises at the first unknown one
            return self._feed_frames_one_by_one(t, code, value)
        # Before the outage: the state's time after each frame is the running maximum of the
        # frames with a finite value (those older than the last accepted one do not raise it,
        # NaN times are skipped by fmax), never below the current time.
        finite = np.isfinite(value)
        if np.count_nonzero(finite) == n:
            t_out = np.fmax.accumulate(t)
        else:
            t_out = np.fmax.accumulate(np.where(finite, t, _NAN))
        t_now = self.t
        if not t_out[0] >= t_now:
            np.fmax(t_out, t_now, out=t_out)
        t_last = float(t_out[-1])
        # No frame passes the timeout if even the latest does not (rounding is monotone).
        if t_last - self._last_fix_t > self._gps_timeout_s:
            return self._feed_frames_with_timeout(t, code, value, t_out)
        k = self._stored_count
        end = k + n
        if end <= len(self._stored_t):
            self._stored_t[k:end] = t
            self._stored_code[k:end] = code
            self._stored_value[k:end] = value
            self._stored_count = end
        else:
            self._store(t, code, value)
        self.t = t_last
        nan, false = _constant_columns(n)
        return _new_tuple(FrameEstimates, (t_out, nan, nan, nan, nan, false))

    def feed_block(
        self,
        t: np.ndarray,
        code: np.ndarray,
        value: np.ndarray,
        gps_at: np.ndarray,
        gps_t: np.ndarray,
        gps_lat: np.ndarray,
        gps_lon: np.ndarray,
        gps_valid: np.ndarray,
    ) -> tuple[FrameEstimates, FrameEstimates]:
        """CAN frames (times [s], signal codes, values in CAN units) and GPS receiver outputs
        (times [s], lat, lon [deg], validity) in one call. ``gps_at[j]`` is the number of this
        call's CAN frames that arrive before GPS output j (non-decreasing, 0..len(t)); frames
        and outputs otherwise keep their order. Same effect as feeding them in that arrival
        order with :meth:`feed_can_frames` / :meth:`feed_gps`.

        :return: the estimates (``t``, ``dr_x``, ``dr_y``, ``mm_x``, ``mm_y``, ``end_of_map``)
            after each CAN frame and after each GPS output.
        :raises ValueError: before anything is fed, for frame arrays as in
            :meth:`feed_can_frames`, GPS arrays that are not 1-D of one length, and a
            ``gps_at`` that is not integral, non-decreasing and within 0..len(t); otherwise
            what the feeding in arrival order raises, with the same state.
        """
        t, code, value = _frame_arrays(t, code, value, "feed_block")
        at, gps, valid = _gps_outputs(gps_at, gps_t, gps_lat, gps_lon, gps_valid, len(t))
        if self._blocks_vectorized:  # fast paths for this class only
            if self._in_outage:
                return self._feed_block_in_outage(t, code, value, at, gps, valid)
            if not self._fixes and at:
                # Before the first fix every frame is held: the plain loop up to the first
                # output, then the rest of the block as a block.
                g = at[0]
                head = self._feed_block_in_order(t[:g], code[:g], value[:g], at[:1],
                                                 tuple(column[:1] for column in gps), valid[:1])
                rest = self.feed_block(t[g:], code[g:], value[g:],
                                       np.asarray(at[1:], dtype=np.intp) - g, gps[0][1:],
                                       gps[1][1:], gps[2][1:], np.asarray(valid[1:], bool))
                return (_concat_estimates([head[0], rest[0]]),
                        _concat_estimates([head[1], rest[1]]))
            # An unknown code raises in the middle of the arrival order, which only the plain
            # loop reproduces.
            if self._fixes and codes_are_valid(code):
                out = self._feed_block_before_outage(t, code, value, at, gps, valid)
                if out is not None:
                    return out
        return self._feed_block_in_order(t, code, value, at, gps, valid)

    def feed(self, frame: CanFrame | GpsFix) -> None:
        """Dispatch a :class:`CanFrame` or a :class:`GpsFix`."""
        if isinstance(frame, CanFrame):
            self.feed_can(frame.t, frame.signal, frame.value)
        elif isinstance(frame, GpsFix):
            self.feed_gps(frame.t, frame.lat, frame.lon, frame.valid)
        else:
            raise TypeError(f"expected CanFrame or GpsFix, got {type(frame).__name__}")

    # ------------------------------------------------------------------ outputs

    @property
    def dr_heading(self) -> float:
        """Dead-reckoning heading [rad] in [0, 2π), CCW from east; NaN before the outage."""
        if self.dead_reckoner is None:
            return _NAN
        return wrap_heading(self.dead_reckoner.psi)

    @property
    def out_of_order_count(self) -> int:
        """CAN frames ignored because older than a frame already used."""
        if self._stored_count:
            self._fold_stored_frames()
        dr = self.dead_reckoner
        return self._gps_phase_out_of_order + (dr.out_of_order_count if dr else 0)

    @property
    def invalid_count(self) -> int:
        """CAN frames ignored because of a non-finite value or timestamp."""
        if self._stored_count:
            self._fold_stored_frames()
        dr = self.dead_reckoner
        return self._gps_phase_invalid + (dr.invalid_count if dr else 0)

    def estimate(self) -> Estimate:
        """Snapshot of the current state; converts to lat/lon (~25 µs), so not per frame."""
        mm_lat = mm_lon = _NAN
        if self.tangent_plane is not None:
            mm_lon, mm_lat = self.tangent_plane.to_geodetic(self.mm_x, self.mm_y)
        return Estimate(
            t=self.t,
            phase=self.phase,
            dr_x=self.dr_x,
            dr_y=self.dr_y,
            dr_heading=self.dr_heading,
            mm_x=self.mm_x,
            mm_y=self.mm_y,
            end_of_map=self.end_of_map,
            mm_lat=mm_lat,
            mm_lon=mm_lon,
        )

    # ------------------------------------------------------------------ internals

    def _feed_can_before_outage(self, t: float, signal: str, value: float) -> None:
        if self._stored_count:  # frames of feed_can_frames come first
            self._fold_stored_frames()
        if signal not in _KNOWN_SIGNALS:
            raise ValueError(f"unknown CAN signal {signal!r}")
        if not t >= self._last_can_t:
            if t < self._last_can_t:
                self._gps_phase_out_of_order += 1
            else:
                self._gps_phase_invalid += 1
            return
        if not -_INF < value < _INF:
            self._gps_phase_invalid += 1
            return
        if t - self._last_fix_t > self._gps_timeout_s:
            self._begin_outage(t)
            self.feed_can(t, signal, value)
            return
        self._last_can_t = t
        if not t <= self.t:
            self.t = t
        if t <= self._last_fix_t:
            self._held_at_fix[signal] = value
        else:
            self._pending.append((t, signal, value))

    def _begin_outage(self, t_detected: float) -> None:
        if self._stored_count:
            self._fold_stored_frames()
        if len(self._fixes) < 2:
            raise LocalizationError(
                f"GPS outage detected at t={t_detected} s after {len(self._fixes)} valid "
                "fix(es); initialization needs at least 2 (origin and initial heading)"
            )
        cfg = self.config
        t_fix, lat_r, lon_r = self._fixes[-1]
        plane = TangentPlane(lat_r, lon_r)
        map_x, map_y = plane.to_local(self._map_lon, self._map_lat)
        map_xy = np.column_stack((map_x, map_y))
        map_xy.setflags(write=False)
        matcher = ArcLengthMatcher(map_xy)
        x1, y1 = matcher.start(0.0, 0.0)
        psi0, source = self._initial_heading(plane, matcher)
        dr = DeadReckoner(
            wheelbase_m=cfg.wheelbase_m,
            steering_ratio=cfg.steering_ratio,
            heading_source=cfg.heading_source,
            x=0.0,
            y=0.0,
            psi=psi0,
            t0=t_fix,
        )
        for name, value in self._held_at_fix.items():
            dr.feed(t_fix, name, value)

        self.tangent_plane = plane
        self.map_xy = map_xy
        self.matcher = matcher
        self.dead_reckoner = dr
        self.reference_lat = lat_r
        self.reference_lon = lon_r
        self.initial_heading_rad = wrap_heading(psi0)
        self.initial_heading_source = source
        self.outage_detected_t = float(t_detected)
        self.phase = PHASE_OUTAGE
        self.t = t_fix
        self.dr_x = 0.0
        self.dr_y = 0.0
        self.mm_x = self._offset_x = x1
        self.mm_y = self._offset_y = y1
        self._batch_d0 = 0.0
        self._samples = 0
        self._in_outage = True
        pending = self._pending
        self._pending = []
        self._held_at_fix = {}
        self._stored_t = self._stored_code = self._stored_value = _EMPTY
        if self._blocks_vectorized and len(pending) > 1:
            t, names, values = zip(*pending, strict=True)
            codes = np.array([SIGNAL_CODES[name] for name in names], dtype=np.int8)
            self._feed_outage_frames(np.array(t), codes, np.array(values), False)
            return
        for t, name, value in pending:
            self.feed_can(t, name, value)

    def _initial_heading(self, plane: TangentPlane, matcher: ArcLengthMatcher) -> tuple[float, str]:
        """ψ0 [rad] from the last fix and the fix ``heading_fix_span`` before it.

        Falls back to older fixes when they coincide with the last one (vehicle standing), and
        to the heading of the map segment the origin projects onto when all do.
        """
        fixes = list(self._fixes)
        lats = np.array([f[1] for f in fixes])
        lons = np.array([f[2] for f in fixes])
        xs, ys = plane.to_local(lons, lats)
        last = len(fixes) - 1
        for j in range(max(last - self.config.heading_fix_span, 0), -1, -1):
            dx = float(xs[last] - xs[j])
            dy = float(ys[last] - ys[j])
            if math.hypot(dx, dy) >= MIN_HEADING_BASELINE_M:
                return math.atan2(dy, dx), "gps_fixes"
        return segment_heading(matcher.vertices_xy, matcher.segment_index), "map"

    def _close_batch(self) -> None:
        """End of batch i: move p along the map by s_i and start batch i + 1 from there."""
        dr = self.dead_reckoner
        matcher = self.matcher
        was_past_end = matcher.end_of_map
        x, y = matcher.advance(dr.distance_m - self._batch_d0)
        # Re-initialize the DR at p_{i+1}. Past the end the offset stays: the estimate
        # continues as DR from the last vertex.
        self._start_batch_at(None if was_past_end else (x, y))

    def _start_batch_at(self, point: tuple[float, float] | None) -> None:
        """Begin the next batch with the DR re-initialized at ``point`` [m] (None: keep the
        current offset) and publish the estimate."""
        dr = self.dead_reckoner
        if point is not None:
            self._offset_x = point[0] - dr.x
            self._offset_y = point[1] - dr.y
        self._batch_d0 = dr.distance_m
        self._samples = 0
        self.batch_count += 1
        if self.matcher.end_of_map:
            self.end_of_map = True
            self._estimate_along_map = False
        self.t = dr.t
        self.dr_x = dr.x
        self.dr_y = dr.y
        self.mm_x = dr.x + self._offset_x
        self.mm_y = dr.y + self._offset_y

    # ------------------------------------------------------------------ blocks of frames

    def _no_frames(self) -> FrameEstimates:
        empty = np.empty(0)
        return FrameEstimates(empty, empty, empty, empty, empty, np.empty(0, dtype=bool))

    def _feed_frames_one_by_one(
        self, t: np.ndarray, code: np.ndarray, value: np.ndarray, outputs: bool = True
    ) -> FrameEstimates | None:
        """feed_can per frame, recording the outputs: subclasses, the along-map estimate and the
        rare cases the vectorized path does not cover."""
        feed_can = self.feed_can
        names = [
            ALL_SIGNALS[c] if 0 <= c < _N_SIGNALS else f"signal code {c}" for c in code.tolist()
        ]
        if not outputs:
            for frame in zip(t.tolist(), names, value.tolist(), strict=True):
                feed_can(*frame)
            return None
        rows = []
        for frame in zip(t.tolist(), names, value.tolist(), strict=True):
            feed_can(*frame)
            rows.append((self.t, self.dr_x, self.dr_y, self.mm_x, self.mm_y, self.end_of_map))
        if not rows:
            return self._no_frames()
        a = np.array(rows, dtype=np.float64)
        return FrameEstimates(a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4], a[:, 5] != 0.0)

    def _store(self, t: np.ndarray, code: np.ndarray, value: np.ndarray) -> None:
        """Keep (a copy of) frames received before the outage, no timeout among them."""
        k = self._stored_count
        n = len(t)
        if k + n > _MAX_STORED_FRAMES:
            if k:
                self._fold_stored_frames()
            if n > _MAX_STORED_FRAMES:
                self._fold(t, code, value)
                return
            k = 0
        if not len(self._stored_t):
            self._stored_t = np.empty(_MAX_STORED_FRAMES)
            self._stored_code = np.empty(_MAX_STORED_FRAMES, dtype=np.int8)
            self._stored_value = np.empty(_MAX_STORED_FRAMES)
        end = k + n
        self._stored_t[k:end] = t
        self._stored_code[k:end] = code  # valid codes: int8 holds them
        self._stored_value[k:end] = value
        self._stored_count = end

    def _fold_stored_frames(self) -> None:
        """Apply the stored frames (see :meth:`_fold`) and empty the store."""
        k = self._stored_count
        self._stored_count = 0
        self._fold(self._stored_t[:k], self._stored_code[:k], self._stored_value[:k])

    def _fold(self, t: np.ndarray, code: np.ndarray, value: np.ndarray) -> None:
        """Apply frames received before the outage as :meth:`_feed_can_before_outage` would
        have, one by one: counters, the last accepted time, the values held at the last fix and
        the frames after it. Valid at any moment, since which fix a frame belongs to depends
        only on the last fix time now (accepted frames arrive in time order) — except before the
        first fix, when every frame is held: :meth:`feed_gps` folds at the first fix."""
        accepted, t_after, out_of_order = accepted_frames(t, value, self._last_can_t)
        t_acc = t[accepted]
        n_acc = len(t_acc)
        self._gps_phase_out_of_order += out_of_order
        self._gps_phase_invalid += len(t) - n_acc - out_of_order
        if n_acc == 0:
            return
        self._last_can_t = float(t_after[-1])
        code_acc = code[accepted]
        value_acc = value[accepted]
        # Accepted frames up to the last fix are the held values, the later ones are pending.
        n_held = int(np.searchsorted(t_acc, self._last_fix_t, side="right"))
        if n_held:
            held_codes = code_acc[:n_held]
            found = []
            for c in range(_N_SIGNALS):
                at = np.flatnonzero(held_codes == c)
                if len(at):
                    found.append((int(at[0]), c, float(value_acc[at[-1]])))
            held = self._held_at_fix
            for _first, c, last_value in sorted(found):  # new names in order of appearance
                held[ALL_SIGNALS[c]] = last_value
        if n_held < n_acc:
            self._pending.extend(
                zip(
                    t_acc[n_held:].tolist(),
                    [ALL_SIGNALS[c] for c in code_acc[n_held:].tolist()],
                    value_acc[n_held:].tolist(),
                    strict=True,
                )
            )

    def _feed_frames_with_timeout(
        self, t: np.ndarray, code: np.ndarray, value: np.ndarray, t_out: np.ndarray
    ) -> FrameEstimates:
        """Before the outage, a block in which the GPS timeout may fire: the frames before the
        first accepted frame past the timeout as usual, the outage from that frame on."""
        if self._stored_count:
            self._fold_stored_frames()
        accepted, _t_after, _ooo = accepted_frames(t, value, self._last_can_t)
        late = (t - self._last_fix_t > self._gps_timeout_s) & accepted
        n = len(t)
        j = int(np.argmax(late)) if late.any() else n
        if j:
            self._store(t[:j], code[:j], value[:j])
            self.t = float(t_out[j - 1])
        if j == n:
            nan, false = _constant_columns(n)
            return FrameEstimates(t_out, nan, nan, nan, nan, false)
        self._begin_outage(float(t[j]))
        rest = self._feed_outage_frames(t[j:], code[j:], value[j:], True)
        if j == 0:
            return rest
        nan, false = _constant_columns(j)
        return FrameEstimates(
            np.concatenate((t_out[:j], rest.t)),
            np.concatenate((nan, rest.dr_x)),
            np.concatenate((nan, rest.dr_y)),
            np.concatenate((nan, rest.mm_x)),
            np.concatenate((nan, rest.mm_y)),
            np.concatenate((false, rest.end_of_map)),
        )

    def _feed_outage_frames(
        self, t: np.ndarray, code: np.ndarray, value: np.ndarray, outputs: bool
    ) -> FrameEstimates | None:
        """The outage part of :meth:`feed_can_frames` (``outputs``: build the per-frame ones).

        Vectorized dead reckoning (:mod:`localizer.frame_block`), a Python loop over the batch
        ends only. Falls back to feed_can per frame where the two could differ: the along-map
        estimate, unknown codes, an infinite time, a non-finite state, or attributes out of
        step with the dead reckoner (after an exception inside feed_can)."""
        dr = self.dead_reckoner
        if (
            self._estimate_along_map
            or not codes_are_valid(code)
            or not (self.t == dr.t and self.dr_x == dr.x and self.dr_y == dr.y)
        ):
            return self._feed_frames_one_by_one(t, code, value, outputs)
        # inf - inf or an overflow only arise where the block goes to feed_can after all.
        with np.errstate(all="ignore"):
            return self._feed_outage_block(t, code, value, outputs)

    def _feed_outage_block(
        self, t: np.ndarray, code: np.ndarray, value: np.ndarray, outputs: bool
    ) -> FrameEstimates | None:
        """:meth:`_feed_outage_frames` once the fallbacks decidable up front are excluded."""
        dr = self.dead_reckoner
        n = len(t)
        dt = np.empty(n)
        dt[0] = t[0] - dr.t
        np.subtract(t[1:], t[:-1], out=dt[1:])
        if np.count_nonzero(dt >= 0.0) == n and np.count_nonzero(np.isfinite(value)) == n:
            # The usual block: every frame accepted (times in order, values finite).
            index = None
            n_acc = n
            out_of_order = 0
            code_acc = code
            block = dead_reckon_block(dr, t, code, value, dt)
        else:
            accepted, t_after, out_of_order = accepted_frames(t, value, dr.t)
            if t_after[-1] == _INF:  # feed's dt = inf - inf is NaN: rare, leave it to feed
                return self._feed_frames_one_by_one(t, code, value, outputs)
            index = accepted.nonzero()[0]
            n_acc = len(index)
            code_acc = code[index]
            block = dead_reckon_block(dr, t[index], code_acc, value[index]) if n_acc else None
        if n_acc == 0:
            dr.out_of_order_count += out_of_order
            dr.invalid_count += n - out_of_order
            if not outputs:
                return None
            return FrameEstimates(
                t_after,
                np.full(n, self.dr_x),
                np.full(n, self.dr_y),
                np.full(n, self.mm_x),
                np.full(n, self.mm_y),
                np.full(n, self.end_of_map),
            )
        if not block.is_finite():
            return self._feed_frames_one_by_one(t, code, value, outputs)
        apply_block(dr, block, out_of_order, n - n_acc - out_of_order)

        # Batch ends: every batch_size-th accepted clock-signal frame, counting on from the
        # samples of the current batch.
        size = self._batch_size
        clock = np.flatnonzero(code_acc == SIGNAL_CODES[self._clock_signal])
        samples = self._samples
        ends = clock[size - samples - 1 :: size]
        self._samples = (samples + len(clock)) % size
        offset_x = self._offset_x
        offset_y = self._offset_y
        end_of_map = self.end_of_map
        if len(ends):
            matcher = self.matcher
            d0 = self._batch_d0
            after = ends + 1  # entry k of the block arrays: after the k-th accepted frame
            offsets_x = [offset_x]
            offsets_y = [offset_y]
            past_end = [end_of_map]
            distances = block.distance_m[after].tolist()
            lengths = [d - d_before for d, d_before in
                       zip(distances, [d0, *distances[:-1]], strict=True)]
            was_past_end = matcher.end_of_map
            pxs, pys, past = matcher.advance_many(lengths)
            for px, py, x, y, past_now in zip(pxs, pys, block.x[after].tolist(),
                                              block.y[after].tolist(), past, strict=True):
                if not was_past_end:  # past the end the offset stays (DR from the last vertex)
                    offset_x = px - x
                    offset_y = py - y
                was_past_end = past_now
                end_of_map = end_of_map or past_now
                offsets_x.append(offset_x)
                offsets_y.append(offset_y)
                past_end.append(end_of_map)
            d0 = distances[-1]
            self._batch_d0 = d0
            self._offset_x = offset_x
            self._offset_y = offset_y
            self.batch_count += len(ends)
            self.end_of_map = end_of_map
        x = dr.x
        y = dr.y
        self.t = dr.t
        self.dr_x = x
        self.dr_y = y
        self.mm_x = x + offset_x
        self.mm_y = y + offset_y
        if not outputs:
            return None
        # The outputs after a frame are the DR state after it (plus the batch's offset): a frame
        # that does not move the state leaves them as they were.
        if index is None:
            t_after = t.copy()
            dr_x = block.x[1:]
            dr_y = block.y[1:]
            end_frames = ends
        else:
            state = np.add.accumulate(accepted, dtype=np.intp)
            dr_x = block.x[state]
            dr_y = block.y[state]
            end_frames = index[ends]
        if len(ends):
            batch = np.zeros(n, dtype=np.intp)
            batch[end_frames] = 1
            np.add.accumulate(batch, out=batch)
            mm_x = dr_x + np.array(offsets_x)[batch]
            mm_y = dr_y + np.array(offsets_y)[batch]
            past = np.array(past_end)[batch]
        else:
            mm_x = dr_x + offset_x
            mm_y = dr_y + offset_y
            past = np.full(n, end_of_map)
        return FrameEstimates(t_after, dr_x, dr_y, mm_x, mm_y, past)

    # ------------------------------------------------------------------ blocks with GPS

    def _feed_block_in_order(
        self,
        t: np.ndarray,
        code: np.ndarray,
        value: np.ndarray,
        at: list[int],
        gps: tuple[np.ndarray, np.ndarray, np.ndarray],
        valid: list[bool],
    ) -> tuple[FrameEstimates, FrameEstimates]:
        """:meth:`feed_block` as the plain alternating loop of :meth:`feed_can_frames` and
        :meth:`feed_gps`: the reference, and the path wherever a fast one does not apply."""
        frames: list[FrameEstimates] = []
        rows: list[tuple] = []
        start = 0
        gps_t, gps_lat, gps_lon = (column.tolist() for column in gps)
        for g, fix_t, lat, lon, fix_valid in zip(at, gps_t, gps_lat, gps_lon, valid, strict=True):
            if g > start:
                frames.append(self.feed_can_frames(t[start:g], code[start:g], value[start:g]))
                start = g
            self.feed_gps(fix_t, lat, lon, fix_valid)
            rows.append((self.t, self.dr_x, self.dr_y, self.mm_x, self.mm_y, self.end_of_map))
        if start < len(t) or not frames:
            frames.append(self.feed_can_frames(t[start:], code[start:], value[start:]))
        return _concat_estimates(frames), _estimates_of_rows(rows)

    def _feed_block_before_outage(
        self,
        t: np.ndarray,
        code: np.ndarray,
        value: np.ndarray,
        at: list[int],
        gps: tuple[np.ndarray, np.ndarray, np.ndarray],
        valid: list[bool],
    ) -> tuple[FrameEstimates, FrameEstimates] | None:
        """:meth:`feed_block` before the outage, at least one fix stored, valid codes.

        The frames up to the first invalid output are stored once (as
        :meth:`feed_can_frames` stores them), the valid fixes appended; then the outage
        begins at the invalid output and the rest goes through :meth:`_feed_block_in_outage`.
        None, with nothing changed, where a CAN frame might pass the GPS timeout: the caller
        then takes the plain loop."""
        n = len(t)
        m = len(at)
        k = valid.index(False) if False in valid else m  # the output that begins the outage
        n_gps = at[k] if k < m else n  # frames before it
        at_k = at[:k] if k < m else at
        t_now = self.t  # not NaN: a fix is stored
        if n_gps:
            tg = t[:n_gps] if n_gps < n else t
            vg = value[:n_gps] if n_gps < n else value
            # The state's time after each frame, fixes aside: as in feed_can_frames.
            finite = np.isfinite(vg)
            if np.count_nonzero(finite) == n_gps:
                t_out = np.fmax.accumulate(tg)
            else:
                t_out = np.fmax.accumulate(np.where(finite, tg, _NAN))
            if not t_out[0] >= t_now:
                np.fmax(t_out, t_now, out=t_out)
            times = memoryview(t_out)  # Python floats, cheaper than indexing the array
            t_end = times[n_gps - 1]
        else:
            t_out = times = None
            t_end = t_now
        timeout = self._gps_timeout_s
        last = self._last_fix_t
        taken: list[tuple[float, float, float]] = []
        raise_from: list[tuple[int, float]] = []  # (frame, fix time): t_out[frame:] >= fix time
        gps_state_t: list[float] = []  # the state's time after each output
        gps_t, gps_lat, gps_lon = gps[0].tolist(), gps[1].tolist(), gps[2].tolist()
        # One test for all coordinates (a NaN or an infinity, or an overflow, makes the sum
        # non-finite; then each fix is tested).
        isfinite = math.isfinite
        all_finite = isfinite(sum(gps_lat) + sum(gps_lon))
        # zip stops after output k - 1 (at_k); the gps lists run on.
        for g, fix_t, lat, lon in zip(at_k, gps_t, gps_lat, gps_lon, strict=False):
            before = times[g - 1] if g else t_now  # the state's time before output j, fixes aside
            # No accepted frame before output j (t <= t_out) is past the timeout of the last
            # fix before it: then none of them is. Else the plain loop (the exact frame).
            if before - last > timeout:
                return None
            # feed_gps's test (a fix is stored): finite and newer than the last one.
            if last < fix_t < _INF and (all_finite or (isfinite(lat) and isfinite(lon))):
                taken.append((fix_t, lat, lon))
                last = fix_t
                if g < n_gps and times[g] < fix_t:
                    raise_from.append((g, fix_t))
            gps_state_t.append(before if before >= last else last)
        if n_gps and t_end - last > timeout:
            return None

        # No timeout: the GPS phase part, as feed_can_frames and feed_gps would leave it.
        if n_gps:
            for g, fix_t in raise_from:  # frames after a fix newer than them: t is the fix's
                tail = t_out[g:]
                np.fmax(tail, fix_t, out=tail)
            k_stored = self._stored_count
            end = k_stored + n_gps
            if end <= len(self._stored_t):
                self._stored_t[k_stored:end] = tg
                self._stored_code[k_stored:end] = code[:n_gps]
                self._stored_value[k_stored:end] = vg
                self._stored_count = end
            else:
                self._store(tg, code[:n_gps], vg)
            nan, false = _constant_columns(n_gps)
            frames = _new_tuple(FrameEstimates, (t_out, nan, nan, nan, nan, false))
        else:
            frames = self._no_frames()
        self.t = t_end if t_end >= last else last
        self.ignored_fix_count += k - len(taken)
        if taken:
            self._fixes.extend(taken)
            self._last_fix_t = self.last_fix_t = last
            if len(self._fixes) >= 2:
                self.phase = PHASE_GPS
            # The frames pending since the block's first fix (stored ones come after them).
            if self._pending and self._pending[0][0] <= last:
                self._hold_pending_up_to(last)
        if k == m:
            nan, false = _constant_columns(m)
            gps_out = np.array(gps_state_t, dtype=_F64)
            return frames, _new_tuple(FrameEstimates, (gps_out, nan, nan, nan, nan, false))

        # Output k begins the outage (raises like feed_gps with < 2 fixes).
        self._begin_outage(float(gps[0][k]))
        rows = [(s, _NAN, _NAN, _NAN, _NAN, False) for s in gps_state_t]
        rows.append((self.t, self.dr_x, self.dr_y, self.mm_x, self.mm_y, self.end_of_map))
        rest_frames, rest_gps = self._feed_block_in_outage(
            t[n_gps:],
            code[n_gps:],
            value[n_gps:],
            [g - n_gps for g in at[k + 1 :]],
            tuple(g[k + 1 :] for g in gps),
            valid[k + 1 :],
        )
        return (
            _concat_estimates([frames, rest_frames]),
            _concat_estimates([_estimates_of_rows(rows), rest_gps]),
        )

    def _feed_block_in_outage(
        self,
        t: np.ndarray,
        code: np.ndarray,
        value: np.ndarray,
        at: list[int],
        gps: tuple[np.ndarray, np.ndarray, np.ndarray],
        valid: list[bool],
    ) -> tuple[FrameEstimates, FrameEstimates]:
        """:meth:`feed_block` in the outage (valid codes): an output only counts if valid, so
        the frames go in one pass, cut only at valid outputs (whose count must be right if a
        frame raises); the outputs' estimates are those after the frames before them."""
        n = len(t)
        if at and not at[0]:  # outputs before the first frame: the state before the block
            before = (self.t, self.dr_x, self.dr_y, self.mm_x, self.mm_y, self.end_of_map)
        if True in valid:
            if not codes_are_valid(code):
                return self._feed_block_in_order(t, code, value, at, gps, valid)
            parts: list[FrameEstimates] = []
            start = 0
            for g, fix_valid in zip(at, valid, strict=True):
                if fix_valid:
                    if g > start:
                        chunk = (t[start:g], code[start:g], value[start:g])
                        parts.append(self._feed_outage_frames(*chunk, True))
                        start = g
                    self.fixes_after_outage_count += 1
            if start < n:
                parts.append(self._feed_outage_frames(t[start:], code[start:], value[start:], True))
            frames = _concat_estimates(parts) if parts else self._no_frames()
        elif n:
            frames = self._feed_outage_frames(t, code, value, True)
        else:
            frames = self._no_frames()
        if not at:
            return frames, _no_estimates()
        if at[0]:  # every output comes after a frame
            index = np.array(at, dtype=np.intp)
            index -= 1
            f_t, f_dr_x, f_dr_y, f_mm_x, f_mm_y, f_end = frames
            gps_out = (
                f_t[index],
                f_dr_x[index],
                f_dr_y[index],
                f_mm_x[index],
                f_mm_y[index],
                f_end[index],
            )
            return frames, _new_tuple(FrameEstimates, gps_out)
        columns = []
        for column, first in zip(frames, before, strict=True):
            ext = np.empty(n + 1, dtype=column.dtype)
            ext[0] = first
            ext[1:] = column
            columns.append(ext[at])
        return frames, _new_tuple(FrameEstimates, tuple(columns))


def _frame_arrays(t, code, value, caller: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The frame arguments as float64 / integer arrays, 1-D of one length, else ValueError."""
    if type(t) is not np.ndarray or t.dtype is not _F64:  # asarray costs ~0.2 µs
        t = np.asarray(t, dtype=_F64)
    if type(value) is not np.ndarray or value.dtype is not _F64:
        value = np.asarray(value, dtype=_F64)
    code = np.asarray(code)
    if code.dtype.kind not in "iu":
        code = _as_codes(code)
    if t.ndim != 1 or value.shape != t.shape or code.shape != t.shape:
        raise ValueError(f"{caller}: t, code and value must be 1-D of equal length")
    return t, code, value


def _as_codes(code: object) -> np.ndarray:
    """Signal codes (not of an integer dtype) as an integer array; a non-integral code becomes
    -1 (unknown)."""
    code = np.asarray(code)
    kind = code.dtype.kind
    if kind == "b":
        return code.astype(np.int8)
    if kind == "f":
        known = (code >= 0) & (code < _N_SIGNALS) & (code == np.floor(code))
        return np.where(known, code, -1).astype(np.int8)
    raise ValueError(f"feed_can_frames: signal codes must be integers, got dtype {code.dtype}")


_constant_cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _constant_columns(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Read-only NaN and False arrays of length n, shared (the outputs before the outage)."""
    columns = _constant_cache.get(n)
    if columns is None:
        nan = np.full(n, _NAN)
        false = np.zeros(n, dtype=bool)
        nan.setflags(write=False)
        false.setflags(write=False)
        columns = (nan, false)
        if len(_constant_cache) < 256:
            _constant_cache[n] = columns
    return columns


def _gps_outputs(
    gps_at: object, gps_t: object, gps_lat: object, gps_lon: object, gps_valid: object, n: int
) -> tuple[list[int], tuple[np.ndarray, np.ndarray, np.ndarray], list[bool]]:
    """The GPS arguments of :meth:`ArcLengthLocalizer.feed_block`, checked: positions and
    validity (bool(x) of each entry, as feed_gps sees it) as lists (cheaper to loop over),
    (t [s], lat, lon [deg]) as float64 arrays."""
    at = np.asarray(gps_at)
    ft = np.asarray(gps_t, _F64)  # no copy for float64 arrays
    lat = np.asarray(gps_lat, _F64)
    lon = np.asarray(gps_lon, _F64)
    valid = np.asarray(gps_valid, bool)
    shape = at.shape
    if (
        len(shape) != 1
        or ft.shape != shape
        or lat.shape != shape
        or lon.shape != shape
        or valid.shape != shape
    ):
        raise ValueError("feed_block: gps_at and the GPS arrays must be 1-D of equal length")
    positions = at.tolist()
    if positions:
        if at.dtype.kind not in "iu":
            raise ValueError(f"feed_block: gps_at must be integers, got dtype {at.dtype}")
        if not (positions == sorted(positions) and positions[0] >= 0 and positions[-1] <= n):
            raise ValueError("feed_block: gps_at must be non-decreasing within 0..len(t)")
    return positions, (ft, lat, lon), valid.tolist()


def _no_estimates() -> FrameEstimates:
    """Empty estimates (shared read-only arrays)."""
    nan, false = _constant_columns(0)
    return _new_tuple(FrameEstimates, (nan, nan, nan, nan, nan, false))


def _estimates_of_rows(rows: list[tuple]) -> FrameEstimates:
    """FrameEstimates from (t, dr_x, dr_y, mm_x, mm_y, end_of_map) rows."""
    if not rows:
        return _no_estimates()
    a = np.array(rows, dtype=np.float64)
    return FrameEstimates(a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4], a[:, 5] != 0.0)


def _concat_estimates(parts: list[FrameEstimates]) -> FrameEstimates:
    """The estimates of consecutive parts, in order (the part itself if there is one)."""
    nonempty = [p for p in parts if len(p.t)]
    if len(nonempty) <= 1:
        return nonempty[0] if nonempty else parts[0] if parts else _no_estimates()
    return FrameEstimates(*(np.concatenate(columns) for columns in zip(*nonempty, strict=True)))
