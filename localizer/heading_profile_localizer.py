"""Heading-profile map matching: the paper's arc-length matcher plus along-track fixes in bends.

The paper's matcher (:class:`ArcLengthEstimator`) keeps the estimate on the lane at the arc length
the DR travelled: heading drift is removed, but the along-track error is the integrated
wheel-speed error. :class:`HeadingProfileEstimator` corrects the along-track position wherever the
road bends, by matching the heading change the gyro saw against the map's heading profile
θ_map(s), and learns the wheel-speed scale error from those fixes.

State: a Kalman filter on [s, ε] — arc length on the map [m] and the wheel-speed scale error
(measured distance = (1 + ε) × true) — anchored at the outage start (s from the projection of the
last fix, σ ``initial_along_track_std_m``; ε ~ N(0, ``speed_scale_std``²)).

* Prediction, at every batch end: s += Δd / (1 + ε) / (1 - κ(s)·r̂). Δd is the DR distance of the
  batch plus τ·Δv (speed-signal latency ``speed_latency_s``: the DR distance lags the truth by
  τ × the speed change); κ the map curvature; r̂ the last fix's lateral offset from the
  centerline, decaying over ``lateral_offset_length_m`` (in a bend the lane's arc length per metre
  driven depends on the side of the centerline the car is on). Process noise: a random walk of
  ``along_track_noise_m`` per √m.
* Bends: found on the map in advance (:meth:`MapHeadingProfile.turns`): |dθ_map/ds| ≥
  ``turn_min_curvature``, merged when closer than 2 × ``turn_flat_m``, kept when their total
  heading change reaches ``turn_threshold_rad``, padded with ``turn_flat_m`` of road each side.
* Fix, once s passes a bend's far pad: the DR headings over the bend and its pads (resampled on
  the map's arc length through the filter's own s(d)) are aligned with θ_map by
  :func:`align_turn` — unknowns the shift δ, the heading offset c (initial heading error plus the
  heading the gyro bias accumulated) and the bias b (a line in time, so a constant gyro bias does
  not bias δ), solved from moment equations: the *area* form over the bend (exact for a shifted
  profile, insensitive to how the driver rounds the bend) and a line fit on the straight pads.
  The vehicle's heading is taken to follow the map ``heading_lag_m`` behind (driver/steering
  response). δ is the error at the bend's centroid (|θ'|-weighted), a distance Δ behind the
  current s: one measurement z = s - Δ(ε) + δ, H = [1, Δ / (1 + ε)], with
  σ = ``turn_lateral_std_m`` × √(sub-bends) / Δθ (Δθ the bend's total heading change: a change
  Δr of the car's lateral offset across a bend looks like a shift of Δr / Δθ, so the confidence
  grows with the turn's sharpness), fused once per bend; shifts beyond ``turn_search_m`` are
  rejected. ε̂ is updated through the s-ε covariance the prediction built up since the anchored
  start — the first bend already makes the scale observable (weighted against its prior), every
  further bend refines it.
* Output: the matched point on the lane at the filter's s, which it approaches at no more than
  ``correction_rate`` × the distance travelled per batch (no jumps; ≤ 1: it never moves
  backwards). Inside a batch the estimate follows the DR as in the paper.

Options, off by default: ``keep_lateral_offset`` moves the point r̂ off the centerline, where the
last fix was; ``calibrate_speed_scale`` starts ε from the GPS phase (odometer distance / GPS path
length over the last ``speed_calibration_m``), which also removes the along-track error of
straight roads. With both off, on a straight road (and before the first bend) no correction
happens: the estimate is the paper's, bit for bit.

Heading source: whatever the DR integrates (gyro by default, the steering with
``heading_source="steering"``): a few float operations per batch end, one alignment per bend
(at the batch end that passes the bend's far pad).
"""

from __future__ import annotations

import math
from bisect import bisect_right

import numpy as np

from localizer.arc_length_localizer import ArcLengthEstimator
from localizer.config import LocalizerConfig
from localizer.estimator import BatchEnds
from localizer.heading_profile import MapHeadingProfile, MapTurn
from localizer.heading_profile_filter import AlongTrackFilter
from localizer.online_localizer import OnlineLocalizer
from localizer.outage_start import OutageStart
from localizer.polyline import cumulative_arc_length, local_coordinates
from localizer.signals import KPH_PER_MPS, VEHICLE_SPEED
from localizer.turn_alignment import ALIGNMENT_GRID_M, MIN_FLAT_SAMPLES, TurnFix, align_turn

_TWO_PI = 2.0 * math.pi
_NAN = math.nan
_HISTORY_TRIM = 4096  # history samples (batches) before old ones are dropped
_CALIBRATION_SPACING_M = 1.0  # fixes closer than this are skipped by the speed calibration
_MAX_CALIBRATED_SCALE = 0.1  # a calibrated |ε| above this is taken for a failure, not used


class HeadingProfileEstimator:
    """The paper's arc-length matcher with along-track fixes from the heading profile in bends
    (a :class:`~localizer.estimator.BatchEstimator`; method in the module docstring).

    Attributes (NaN / empty before the outage): ``matcher`` (the paper's
    :class:`ArcLengthMatcher`, which it moves), ``heading_profile`` (:class:`MapHeadingProfile`),
    ``map_turns`` (:class:`MapTurn` ahead of the start), ``fixes`` (:class:`TurnFix`, one per bend
    passed), ``along_track_m`` (filter s [m]), ``along_track_std_m``, ``speed_scale_error``
    (ε̂ [-]), ``lateral_offset_m`` (r̂ [m], + left), ``pending_correction_m`` (filter s minus
    the placed point's arc length [m]), ``speed_calibration`` ((ε, σ, GPS length [m]) if
    ``calibrate_speed_scale`` found enough fixes, else None).
    """

    batched = True

    def __init__(self, config: LocalizerConfig) -> None:
        self._config = config
        # The speed-scale calibration reads the odometer of the GNSS phase.
        self.uses_odometer = config.calibrate_speed_scale
        # Its dead reckoning holds the heading while standing and learns the gyro bias there.
        self.zero_velocity_update = config.zupt
        self.paper = ArcLengthEstimator(config)
        self.matcher = None
        self._rate = config.correction_rate
        self._q_along = config.along_track_noise_m**2
        self.heading_profile: MapHeadingProfile | None = None
        self.map_turns: list[MapTurn] = []
        self.fixes: list[TurnFix] = []
        self.along_track_m = _NAN  # filter estimate of s [m]
        self.along_track_std_m = _NAN
        self.speed_scale_error = _NAN  # ε̂ [-]
        self.pending_correction_m = 0.0  # filter s - placed s, still to be applied [m]
        self.lateral_offset_m = _NAN  # r̂: the vehicle's offset left of the centerline [m]
        self.speed_calibration: tuple[float, float, float] | None = None  # (ε, σ, length m)
        self.filter: AlongTrackFilter | None = None
        self._started = False
        # accepted turn fixes' (time [s], heading offset c [rad], bias b [rad/s]), in order
        self._heading_fixes: list[tuple[float, float, float]] = []

    @property
    def end_of_map(self) -> bool:
        """The matched point reached the map's last vertex."""
        return self.paper.end_of_map

    def start(self, outage: OutageStart) -> tuple[float, float]:
        """Begin at the outage start: the first matched point (x, y) [m]."""
        self._outage = outage
        point = self.paper.start(outage)
        self.matcher = self.paper.matcher
        return point

    def heading_offset_at(self, t: np.ndarray) -> np.ndarray:
        """The dead-reckoning heading's error at times ``t`` [s] as the last turn fix before
        each found it [rad]: c + b (t - t_fix) (0 before the first fix). The DR heading minus
        this is the localizer's heading estimate."""
        t = np.asarray(t, float)
        fixes = self._heading_fixes
        if not fixes:
            return np.zeros(t.shape)
        t_fix, c, b = (np.array(col) for col in zip(*fixes, strict=True))
        i = np.searchsorted(t_fix, t, side="right") - 1
        j = np.maximum(i, 0)
        return np.where(i >= 0, c[j] + b[j] * (t - t_fix[j]), 0.0)

    def lookahead(self, s_m: float) -> tuple[float, float]:
        """The matched point advanced along the lane by ``s_m`` [m], without moving it."""
        return self.paper.lookahead(s_m)

    def place(
        self, start_m: float, ends: BatchEnds
    ) -> tuple[list[float | None], list[float | None], list[bool]]:
        """The matched point after each batch (see the module docstring); a batch begins at
        DR distance ``start_m`` [m] or at the previous batch end."""
        xs: list[float | None] = []
        ys: list[float | None] = []
        past: list[bool] = []
        for d, _x, _y, psi, t, v, _angle in zip(*ends, strict=True):
            x, y = self._close_batch(start_m, d, psi, t, v)
            start_m = d
            xs.append(x)
            ys.append(y)
            past.append(self.matcher.end_of_map)
        return xs, ys, past

    # ------------------------------------------------------------------ internals

    def _start_filter(self, start_m: float, psi: float) -> None:
        """Set the filter up at the first batch end (DR distance ``start_m`` [m] when the batch
        began, heading ``psi`` [rad] at its end)."""
        cfg = self._config
        matcher = self.matcher
        profile = MapHeadingProfile(matcher.vertices_xy, cfg.heading_smoothing_m)
        s0 = matcher.arc_length_m
        self.heading_profile = profile
        # Turns ahead of the start whose far pad is still to come.
        self.map_turns = [
            t
            for t in profile.turns(
                cfg.turn_min_curvature,
                cfg.turn_flat_m,
                cfg.turn_threshold_rad,
            )
            if t.end_m > s0
        ]
        self._next_turn = 0
        self._cumulative = cumulative_arc_length(matcher.vertices_xy).tolist()
        self._turns_2pi = _TWO_PI * round((psi - profile.heading(s0)) / _TWO_PI)
        calibration = self._calibrate_speed_scale() if cfg.calibrate_speed_scale else None
        self.speed_calibration = calibration
        # ε starts from the calibration if there is one, else from 0.
        scale, scale_std = calibration[:2] if calibration else (0.0, cfg.speed_scale_std)
        self.filter = AlongTrackFilter(s0, scale, cfg.initial_along_track_std_m**2, scale_std**2)
        self._placed = s0  # arc length of the matched point (the filter's s, rate-limited)
        # Lateral offset of the last fix from the centerline (+ left) [m]; it persists (the
        # driver's wander is slow) and lengthens or shortens the map's arc length per metre
        # driven in bends: ds = dσ / (1 - κ r).
        self._r0 = local_coordinates(matcher.vertices_xy, 0.0, 0.0)[1]
        self.lateral_offset_m = self._r0
        self._s0 = s0
        self._kappa_min = cfg.turn_min_curvature
        self._r_length = cfg.lateral_offset_length_m
        self._s_pred = 0.0  # Σ predicted arc-length steps, no fixes [m] (for the alignment)
        self._keep_lateral = cfg.keep_lateral_offset
        self._d = start_m
        # The speed held at the last fix starts the DR (the latency term's reference).
        self._v = dict(self._outage.held).get(VEHICLE_SPEED, 0.0) / KPH_PER_MPS
        self._latency = cfg.speed_latency_s
        # Whether the estimate may leave the paper's (it does once anything is corrected).
        self._touched = (self._keep_lateral and self._r0 != 0.0) or calibration is not None
        self._xs: list[float] = matcher.vertices_xy[:, 0].tolist()
        self._ys: list[float] = matcher.vertices_xy[:, 1].tolist()
        self._hist_psi: list[float] = [psi - self._turns_2pi]
        self._hist_t: list[float] = [self._outage.t]
        self._hist_s: list[float] = [0.0]
        self._started = True

    def _calibrate_speed_scale(self) -> tuple[float, float, float] | None:
        """ε prior from the GPS phase: odometer distance / GPS path length - 1 over the last
        ``speed_calibration_m`` of fixes (speed latency corrected): (ε, its σ, the GPS path
        length [m]), None if the fixes are too few or too short, or ε implausible."""
        cfg = self._config
        fixes = self._outage.odometer
        if len(fixes) < 3:
            return None
        lats = np.array([f.lat for f in fixes])
        lons = np.array([f.lon for f in fixes])
        xs, ys = self._outage.tangent_plane.to_local(lons, lats)
        # Walk back from the last fix over fixes >= 1 m apart (GPS noise while standing still
        # must not count as distance) until the calibration length is covered.
        kept = [len(fixes) - 1]
        length = 0.0
        for j in range(len(fixes) - 2, -1, -1):
            step = math.hypot(float(xs[kept[-1]] - xs[j]), float(ys[kept[-1]] - ys[j]))
            if step >= _CALIBRATION_SPACING_M:
                kept.append(j)
                length += step
                if length >= cfg.speed_calibration_m:
                    break
        if length < 0.25 * cfg.speed_calibration_m:
            return None
        first, last = fixes[kept[-1]], fixes[-1]
        odo_length = last.distance_m - first.distance_m + cfg.speed_latency_s * (
            last.speed_mps - first.speed_mps
        )
        scale_error = odo_length / length - 1.0
        if not abs(scale_error) <= _MAX_CALIBRATED_SCALE:
            return None
        return scale_error, cfg.speed_calibration_std, length

    def _close_batch(
        self, start_m: float, d: float, psi: float, t: float, v: float
    ) -> tuple[float | None, float | None]:
        """One batch end (DR distance ``d`` [m], ``start_m`` [m] when the batch began, heading
        ``psi`` [rad], time ``t`` [s], speed ``v`` [m/s]): the matched point, (None, None) to
        keep the DR offset."""
        if not self._started:
            self._start_filter(start_m, psi)
        if self.matcher.end_of_map:
            (x,), (y,), _past = self.paper.advance([d - start_m])
            return x, y
        dd = d - self._d
        self._d = d
        # Speed latency: the DR distance lags the truth by τ·(v - v at the fix) [m].
        dd += self._latency * (v - self._v)
        self._v = v
        if dd < 0.0:
            dd = 0.0
        # Predict: s += Δd / (1 + ε) / (1 - κ r̂).
        flt = self.filter
        s = flt.arc_length_m
        step = dd / (1.0 + flt.speed_scale_error)
        kappa = self.heading_profile.slope(s + 0.5 * step)
        r_hat = self._r0 * math.exp(-(s - self._s0) / self._r_length)
        self.lateral_offset_m = r_hat
        if not -self._kappa_min < kappa < self._kappa_min:
            factor = 1.0 - kappa * r_hat
            if factor > 0.5:
                step /= factor
            self._touched = True
        flt.predict(step, self._q_along * dd)
        self._hist_psi.append(psi - self._turns_2pi)
        self._hist_t.append(t)
        self._s_pred += step
        self._hist_s.append(self._s_pred)
        if len(self._hist_s) > _HISTORY_TRIM:
            self._trim()
        turns = self.map_turns
        if self._next_turn < len(turns) and flt.arc_length_m >= turns[self._next_turn].flat_end_m:
            self._fix(turns[self._next_turn], d, t)
            self._next_turn += 1
        s = self.along_track_m = flt.arc_length_m
        self.along_track_std_m = flt.arc_length_std_m
        self.speed_scale_error = flt.speed_scale_error
        if not self._touched:
            self._placed = s
            (x,), (y,), _past = self.paper.advance([d - start_m])
            return x, y
        # Move the matched point with the filter, catching up on corrections at a limited rate.
        placed = self._placed + step
        gap = s - placed
        limit = self._rate * dd
        placed += gap if -limit <= gap <= limit else (limit if gap > 0.0 else -limit)
        self._placed = placed
        self.pending_correction_m = s - placed
        return self._place(placed)

    def _fix(self, turn: MapTurn, d: float, t: float) -> None:
        """Align the DR heading over ``turn`` with the map and fuse the shift into [s, ε]."""
        cfg = self._config
        grid = np.arange(turn.flat_start_m, turn.flat_end_m + 1e-9, ALIGNMENT_GRID_M)
        hist_s = self._hist_s
        # Hypothesis: the samples' arc lengths follow the filter's prediction back from now.
        flt = self.filter
        pred_of_s = self._s_pred - (flt.arc_length_m - grid)
        keep = pred_of_s >= hist_s[0]
        result = None
        if np.count_nonzero(keep) >= 2 * MIN_FLAT_SAMPLES:
            j0 = max(bisect_right(hist_s, float(pred_of_s[keep][0])) - 2, 0)
            hs = np.array(hist_s[j0:])
            psi = np.interp(pred_of_s[keep], hs, np.array(self._hist_psi[j0:]))
            tau = np.interp(pred_of_s[keep], hs, np.array(self._hist_t[j0:])) - t
            result = align_turn(
                self.heading_profile,
                turn,
                grid[keep],
                psi,
                tau,
                cfg.heading_lag_m,
                cfg.turn_min_curvature,
            )
        std = cfg.turn_lateral_std_m * math.sqrt(turn.bends) / turn.heading_change_rad
        if result is None or not abs(result[0]) <= cfg.turn_search_m:
            shift, c, b = result if result is not None else (_NAN, _NAN, _NAN)
            self.fixes.append(TurnFix(turn, shift, std, c, b, False, d))
            return
        shift, c, b = result
        self.fixes.append(TurnFix(turn, shift, std, c, b, True, d))
        self._heading_fixes.append((t, c, b))
        # The shift is the error at the bend's centroid s_c (|θ'|-weighted), a distance Δ behind
        # the current s: z = s - Δ(ε) + noise, so H = [1, ∂(s - Δ)/∂ε] = [1, Δ / (1 + ε)].
        _s_grid, _heading, slope_table = self.heading_profile.arrays()
        w = np.abs(np.interp(grid, _s_grid, slope_table))
        centroid = float(np.dot(grid, w) / w.sum())
        h_e = (flt.arc_length_m - centroid) / (1.0 + flt.speed_scale_error)
        flt.update(shift, std * std, (1.0, h_e))
        self._touched = True

    def _trim(self) -> None:
        """Drop DR history no bend ahead needs (bounded memory on long drives)."""
        turns = self.map_turns
        if self._next_turn < len(turns):
            # ≤ 0 once inside its pads
            needed = turns[self._next_turn].flat_start_m - self.filter.arc_length_m
            keep_from = self._s_pred + min(needed, 0.0) - 2.0 * self._config.turn_search_m
        else:
            keep_from = self._s_pred
        j = bisect_right(self._hist_s, keep_from) - 2
        if j > 0:
            del self._hist_psi[:j], self._hist_t[:j], self._hist_s[:j]

    def _place(self, s: float) -> tuple[float, float]:
        """The matched point at arc length ``s`` [m] (moved there)."""
        matcher = self.matcher
        cum = self._cumulative
        if s >= cum[-1]:
            matcher.advance(s - matcher.arc_length_m + 1e-9)
        else:
            k = max(bisect_right(cum, s) - 1, 0)
            ax, ay = self._xs[k], self._ys[k]
            bx, by = self._xs[k + 1], self._ys[k + 1]
            u = (s - cum[k]) / (cum[k + 1] - cum[k])
            u = 0.0 if u < 0.0 else 1.0 if u > 1.0 else u
            matcher.segment_index = k
            matcher.x = ax + u * (bx - ax)
            matcher.y = ay + u * (by - ay)
        x, y = matcher.x, matcher.y
        if self._keep_lateral:
            theta = self.heading_profile.heading(s)
            r_hat = self.lateral_offset_m
            x -= r_hat * math.sin(theta)
            y += r_hat * math.cos(theta)
        return x, y


class HeadingProfileLocalizer(OnlineLocalizer):
    """DR + arc-length map matching with along-track fixes from the heading profile in bends.

    Constructor, online API and attributes: see :class:`OnlineLocalizer`; the estimator's
    attributes (:class:`HeadingProfileEstimator`: ``fixes``, ``along_track_m``, …) read through.
    With ``between_batches="along_map"`` the estimate between batch ends is the placed point
    advanced along the lane (``keep_lateral_offset`` then applies at batch ends only).
    """

    estimator_class = HeadingProfileEstimator
    description = (
        "arc length + along-track fixes from matching the gyro heading change to the map's "
        "heading profile in bends, with the wheel-speed scale learnt from them"
    )
