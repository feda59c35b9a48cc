"""The lateral part of a branch hypothesis: a Kalman filter of where the car is across its path,
driven by the dead reckoning and held to the lane by the driver's lane keeping.

State: ``n`` the car's offset across the path (left positive) [m], ``delta`` the DR heading's
error (ψ_DR − ψ_true) [rad], ``bias`` its rate (the gyro's bias) [rad/s]. Per batch of ``ds``
metres and ``dt`` seconds, with ``e`` = ψ_DR − θ_path the DR heading against the path's:

* predict: n += ds·sin(e − δ), δ += dt·b, with process noise on both from the turn the path
  made (a gyro scale error makes the heading error jump at a junction; an along-track error,
  or a driver's line through the bend that is not the map's, turns into an offset);
* update: the car keeps to its lane, so n = 0 is observed with the driver's lateral spread σ_w
  [m]; that spread is correlated over ``L`` metres of road (a driver wanders slowly), so one
  batch's observation carries ds/L of an independent one (variance σ_w²·L/ds). Likewise its
  heading keeps to the lane's: e = δ is observed with the driver's heading spread, correlated
  over :data:`HEADING_KEEPING_LENGTH_M` (off junction lanes, where the driver's line is not
  the map's; on a bend widened by the along-track error times the curvature).

Its normalized innovations (ν²/S) are the hypothesis's lateral cost. Estimating the heading error
and the bias from the lane keeping is what tells a gyro drift (which the lane keeping pulls back)
from a lane change (which it cannot, on the old lane): a fixed average of the heading error
either lags a drift or swallows the lane change's heading excursion.

A lane-change hypothesis starts with ``n`` shifted by the lanes' offset (the car is still beside
the new lane) and is *in transition*: it expects the car to reach the new lane within
:data:`LANE_CHANGE_MAX_S`, so its observation is only that n lies between the spawn offset,
shrinking to 0 over that time, and the new lane's centre; its heading is not observed (the car
turns towards the new lane).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

LANE_CHANGE_MAX_S = 8.0
"""A lane change is expected to end within this long after its hypothesis starts [s] (lane
changes take 3-8 s)."""
TRANSITION_END_M = 0.3
"""A lane change's transition ends once the car is within this of the new lane's centre [m] ...
"""
TRANSITION_END_RAD = math.radians(1.0)
"""... and its heading within this of the lane's [rad] (it has turned back)."""
HEADING_KEEPING_LENGTH_M = 20.0
"""Correlation length of the car's heading against its lane's [m]."""
LATERAL_PROCESS_VAR_PER_M = 0.02 ** 2
"""Variance added to n per metre [m²/m]: map shape against the driven road, gyro noise."""
HEADING_PROCESS_VAR_PER_S = 0.001 ** 2
"""Variance added to δ per second [rad²/s]: the gyro's angle random walk and more."""
BIAS_PROCESS_VAR_PER_S = 1e-5 ** 2
"""Variance added to b per second [rad²/s³]: the bias's instability."""


@dataclass(frozen=True)
class LaneKeepingNoise:
    """The filter's noise settings (from :class:`~localizer.config.LocalizerConfig`)."""

    lane_keeping_var_m2: float
    """σ_w² [m²]: the driver's lateral spread about the lane centre."""
    lane_keeping_length_m: float
    """L [m]: the correlation length of that spread."""
    heading_keeping_var_rad2: float
    """The driver's heading spread about the lane's heading [rad²]."""
    turn_scale_var: float
    """Variance of the heading error gained per radian turned [-]."""
    turn_lateral_var_m2: float
    """Variance of the offset gained per radian turned [m²]: the along-track error and the
    driver's line through a bend against the map's turn the offset."""
    junction_var_factor: float = 9.0
    """σ_w² is this much larger on a junction lane (the driver cuts the corner) [-]."""


@dataclass
class LaneKeepingFilter:
    """The state (n [m], δ [rad], b [rad/s]) and its covariance, the upper triangle
    ``p = (P_nn, P_nδ, P_nb, P_δδ, P_δb, P_bb)``."""

    n: float
    delta: float
    bias: float
    p: tuple[float, float, float, float, float, float]
    transition_from_m: float = math.nan
    """A lane change in transition: n at its start [m] (NaN when not in transition)."""
    transition_start_s: float = 0.0
    """When that transition started [s]."""

    @classmethod
    def started(cls, n: float, delta: float, n_var: float, delta_var: float,
                bias_var: float) -> LaneKeepingFilter:
        """At the outage start: offset ``n`` [m] and heading error ``delta`` [rad], their
        variances, the bias 0 ± √``bias_var`` [rad/s]."""
        return cls(n, delta, 0.0, (n_var, 0.0, 0.0, delta_var, 0.0, bias_var))

    def copy(self) -> LaneKeepingFilter:
        return LaneKeepingFilter(self.n, self.delta, self.bias, self.p, self.transition_from_m,
                                 self.transition_start_s)

    @property
    def in_transition(self) -> bool:
        return not math.isnan(self.transition_from_m)

    def shifted(self, shift_m: float, t: float) -> LaneKeepingFilter:
        """A copy on a lane ``shift_m`` [m] to the left (n reduced by it), in transition from
        time ``t`` [s]."""
        out = self.copy()
        out.n -= shift_m
        out.transition_from_m = out.n
        out.transition_start_s = t
        return out

    def predict(self, ds: float, dt: float, e: float, turn_rad: float,
                noise: LaneKeepingNoise) -> None:
        """Move by ``ds`` [m] over ``dt`` [s] with the DR heading ``e`` [rad] against the path's,
        the path having turned by ``turn_rad`` [rad]."""
        a = e - self.delta
        self.n += ds * math.sin(a)
        self.delta += dt * self.bias
        f = -ds * math.cos(a)  # ∂n/∂δ; ∂δ/∂b = dt
        nn, nd, nb, dd, db, bb = self.p
        # P ← F P Fᵀ + Q, F = [[1, f, 0], [0, 1, dt], [0, 0, 1]]
        nd2 = nd + f * dd
        nb2 = nb + f * db
        dd2 = dd + 2.0 * dt * db + dt * dt * bb
        db2 = db + dt * bb
        self.p = (nn + 2.0 * f * nd + f * f * dd + LATERAL_PROCESS_VAR_PER_M * ds
                  + noise.turn_lateral_var_m2 * turn_rad ** 2,
                  nd2 + dt * nb2,
                  nb2,
                  dd2 + HEADING_PROCESS_VAR_PER_S * dt + noise.turn_scale_var * turn_rad ** 2,
                  db2,
                  bb + BIAS_PROCESS_VAR_PER_S * dt)

    def update(self, ds: float, t: float, e: float, turn_rad: float, junction: bool,
               noise: LaneKeepingNoise, map_heading_var: float = 0.0) -> float:
        """Observe the lane keeping over ``ds`` [m] at time ``t`` [s], the DR heading ``e``
        [rad] against the path's, which turned ``turn_rad`` [rad] (on a junction lane if
        ``junction``; the map's heading noise there ``map_heading_var`` [rad²]); the sum of the
        normalized innovations ν²/S [-] (0 when nothing is observed)."""
        if ds <= 0.0:
            return 0.0
        var = noise.lane_keeping_var_m2 * (noise.junction_var_factor if junction else 1.0)
        if self.in_transition:
            edge = self._band_edge(t, e)
            if edge is not None:
                lo, hi = (edge, 0.0) if edge < 0.0 else (0.0, edge)
                if lo <= self.n <= hi:
                    return 0.0
                # late: the DR is not making the move (not a slow wander: uncorrelated). Only
                # scored: the band says when a lane change ends, nothing of the heading error
                nu = min(max(self.n, lo), hi) - self.n
                return nu * nu / (self.p[0] + var)
        nis = self._observe(0, 0.0, var * noise.lane_keeping_length_m / ds)
        if not junction:
            bend = turn_rad / max(ds, 1.0)  # [1/m], over at least a metre (a creeping car)
            var = (noise.heading_keeping_var_rad2 + map_heading_var
                   + noise.turn_lateral_var_m2 * bend * bend)
            nis += self._observe(1, e, var * HEADING_KEEPING_LENGTH_M / ds)
        return nis

    def _band_edge(self, t: float, e: float) -> float | None:
        """In a lane change's transition at time ``t`` [s], the DR heading ``e`` [rad] against
        the path's: the far edge of where the car may still be [m] (from the start offset to 0
        over :data:`LANE_CHANGE_MAX_S`, slowly at first, as a lane change starts); None once
        the change has ended (arrived and turned back, or out of time: the car keeps to the new
        lane from then)."""
        tau = (t - self.transition_start_s) / LANE_CHANGE_MAX_S
        arrived = abs(self.n) < TRANSITION_END_M and abs(e - self.delta) < TRANSITION_END_RAD
        if arrived or tau >= 1.0:
            self.transition_from_m = math.nan
            return None
        return self.transition_from_m * (1.0 - tau * tau)

    def _observe(self, k: int, z: float, r: float) -> float:
        """A scalar observation ``z`` of state ``k`` (0: n, 1: δ) with variance ``r``; ν²/S."""
        nn, nd, nb, dd, db, bb = self.p
        if k == 0:
            pn, pd, pb, nu = nn, nd, nb, z - self.n
        else:
            pn, pd, pb, nu = nd, dd, db, z - self.delta
        s = (nn if k == 0 else dd) + r
        kn, kd, kb = pn / s, pd / s, pb / s
        self.n += kn * nu
        self.delta += kd * nu
        self.bias += kb * nu
        self.p = (nn - kn * pn, nd - kn * pd, nb - kn * pb,
                  dd - kd * pd, db - kd * pb, bb - kb * pb)
        return nu * nu / s
