"""The multi-hypothesis arc-length matcher: the paper's arc-length matching when the route is
unknown (a :class:`~localizer.estimator.BatchEstimator` on a :class:`LaneGraph`).

At the outage start every lane near the last fix (heading within 45° of ψ0) starts a
hypothesis. Each batch moves every hypothesis's matched point along its path by the batch's DR
arc length (:class:`ArcLengthMatcher`, as on a known lane); a path about to end grows by its
lane's successors, one hypothesis per successor at a fork; a hypothesis on a lane with
neighbours may also spawn a lane change (below). Each batch adds to a hypothesis's cost, per
metre travelled:

* ``(r_ψ / branch_heading_std_rad)²``, r_ψ = the DR heading change over the last
  ``branch_window_m`` minus the path's map heading change over the same arc length;
* ``min((r_κ / branch_curvature_std)², branch_curvature_cap)``, r_κ = the same over the last
  :data:`CURVATURE_WINDOW_M`, divided by it (the DR's against the path's curvature: quick to
  tell a branch that starts bending gently, like a slip lane's clothoid; capped, so that a few
  metres where the driven line leaves the map's cannot prune the true branch);
* the same for the steering's curvature, tan(δ)/l (δ the road-wheel angle held at each batch
  end, integrated over the arc length), with ``branch_steering_curvature_std``: the driver
  steers into a branch before the yaw builds up (not with ``heading_source = "steering"``,
  whose DR heading is already the steering's);

and per batch the lateral filter's normalized innovation (:mod:`localizer.lane_keeping_filter`:
the car's offset across the path, the DR heading's error and the gyro's bias, held by the
driver's lane keeping). Every ``lane_change_spacing_m`` a hypothesis on a lane with
neighbours (its car's offset settled) spawns one continuing on each neighbour (a lane change, at
the prior ``lane_change_cost``), whose filter starts beside the new lane, in transition.

Hypotheses more than ``branch_prune_cost`` above the best, beyond ``branch_max_hypotheses``, or
duplicating a cheaper one (same lanes ahead, same place, same offset, both changing lane or
not) are dropped. The estimate is the best
hypothesis's point. The branch is *committed* once every hypothesis on another lane costs at
least ``branch_commit_cost`` more; before that it is ambiguous (``committed_lane`` is "").
Likewise the road (the branch, :attr:`LaneGraph.roads`): ``committed_road`` once every
hypothesis on another road costs that much more (parallel lanes of one road may stay ambiguous
while the branch is certain).
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from localizer.branch_hypothesis import Hypothesis, changed_lane, extended, started, wrap_pi
from localizer.config import LocalizerConfig
from localizer.estimator import BatchEnds
from localizer.lane_graph import LaneGraph, LocalLane, local_lanes, nearest_on_lanes
from localizer.lane_keeping_filter import LaneKeepingFilter, LaneKeepingNoise
from localizer.outage_start import OutageStart

START_HEADING_TOLERANCE_RAD = math.radians(45.0)
"""A lane starts a hypothesis only if its heading at the last fix is within this of ψ0."""
CURVATURE_WINDOW_M = 5.0
"""The curvature residual compares the heading change over this much travel [m]."""
SETTLED_VAR_M2 = 0.5 ** 2
"""A hypothesis spawns lane changes only while its car's offset is known this well [m²] (not
from the fix's error at the outage start, nor just out of a turn: a child would inherit the
doubt and could wait out its transition in it)."""
GROW_AHEAD_M = 40.0
"""A path is extended when less than this lies ahead of its matched point [m]."""

BRANCH_LOG_FIELDS = ("t", "distance_m", "best_lane", "committed_lane", "committed_road",
                     "hypotheses", "margin")
"""Columns of :attr:`BranchEstimator.branch_log`, one row per batch end."""


class BranchEstimator:
    """Multi-hypothesis arc-length matching on a lane graph (a batch estimator).

    Attributes: ``hypotheses`` (the live ones, cheapest first), ``best`` (the estimate's),
    ``committed_lane`` (lane id, "" while ambiguous), ``branch_log`` (per batch end: t [s],
    DR distance [m], the best hypothesis's lane, the committed lane, the number of hypotheses,
    the cost margin to the best rival on another lane), ``graph`` (:class:`LaneGraph`).
    """

    batched = True
    uses_odometer = False
    uses_graph = True

    def __init__(self, config: LocalizerConfig, graph: LaneGraph) -> None:
        self.config = config
        self.graph = graph
        self.lanes: list[LocalLane | None] = []
        self.hypotheses: list[Hypothesis] = []
        self.committed_lane = ""
        self.committed_road = ""
        self.branch_log: list[tuple[float, float, str, str, int, float]] = []
        # (distance, x, y, psi, the steering's heading: ∫ tan(δ)/l ds)
        self._dr: list[tuple[float, float, float, float, float]] = []
        self._steer_psi = 0.0
        self._steer_curvature = 0.0
        self._use_steering = config.heading_source != "steering"  # else psi is the steering's
        self._dr_distance: list[float] = []
        self._psi0 = math.nan
        self._last_t = math.nan
        self._noise = LaneKeepingNoise(config.branch_lane_keeping_std_m ** 2,
                                       config.branch_lane_keeping_length_m,
                                       math.radians(config.branch_lane_heading_std_deg) ** 2,
                                       config.branch_turn_scale_std ** 2,
                                       config.branch_turn_lateral_std_m ** 2)

    # ------------------------------------------------------------------ state

    @property
    def best(self) -> Hypothesis:
        return self.hypotheses[0]

    @property
    def matcher(self):
        """The best hypothesis's :class:`ArcLengthMatcher` (None before the outage)."""
        return self.hypotheses[0].matcher if self.hypotheses else None

    @property
    def end_of_map(self) -> bool:
        """The best hypothesis's matched point reached the end of its path (a dead end)."""
        return bool(self.hypotheses) and self.best.matcher.end_of_map

    @property
    def best_lane(self) -> str:
        """Lane id of the best hypothesis's matched point ("" before the outage)."""
        return self.graph.lane_ids[self.best.lane] if self.hypotheses else ""

    # ------------------------------------------------------------------ estimator API

    def start(self, outage: OutageStart) -> tuple[float, float]:
        """Hypotheses on every lane near the last fix; the first matched point (x, y) [m]."""
        self.lanes = local_lanes(self.graph, outage.tangent_plane)
        self._psi0 = outage.heading_rad
        self._last_t = outage.t
        self.hypotheses = self._starting_hypotheses(outage.heading_rad)
        if not self.hypotheses:
            raise ValueError("lane graph: no lane has a usable shape")
        for h in self.hypotheses:  # unwrapped from ψ0, so that ψ_DR - θ stays near 0
            th = h.heading_at(h.s, 0.5 * self.config.heading_smoothing_m)
            h.theta = outage.heading_rad - wrap_pi(outage.heading_rad - th)
        self._grow(0.0)
        self._update_commitment()
        best = self.best.matcher
        return best.x, best.y

    def place(
        self, start_m: float, ends: BatchEnds
    ) -> tuple[list[float | None], list[float | None], list[bool]]:
        """The best hypothesis's matched point after each batch (None where it began past the
        end of its path) and ``end_of_map`` after each."""
        xs: list[float | None] = []
        ys: list[float | None] = []
        past: list[bool] = []
        before = start_m
        for k, d in enumerate(ends.distance_m):
            was_past = self.end_of_map
            self._step(d - before, d, ends.x[k], ends.y[k], ends.psi[k], ends.t[k],
                       ends.road_wheel_angle_rad[k])
            before = d
            best = self.best.matcher
            xs.append(None if was_past else best.x)
            ys.append(None if was_past else best.y)
            past.append(best.end_of_map)
        return xs, ys, past

    def lookahead(self, s_m: float) -> tuple[float, float]:
        """The best hypothesis's point advanced by ``s_m`` [m] along its path (not moving)."""
        return self.best.matcher.lookahead(s_m)

    # ------------------------------------------------------------------ one batch

    def _step(self, length_m: float, d: float, x: float, y: float, psi: float, t: float,
              road_wheel_rad: float) -> None:
        if not length_m >= 0.0:
            raise ValueError(f"batch arc length must be >= 0 and finite, got {length_m!r}")
        self._grow(length_m)
        for h in self.hypotheses:
            h.matcher.advance(length_m)
        curvature = math.tan(road_wheel_rad) / self.config.wheelbase_m  # the kinematic path's
        if math.isfinite(curvature):  # the trapezoid rule over the batch
            self._steer_psi += 0.5 * (self._steer_curvature + curvature) * length_m
            self._steer_curvature = curvature
        self._dr.append((d, x, y, psi, self._steer_psi))
        self._dr_distance.append(d)
        if length_m > 0.0:
            self._spawn_lane_changes(d, t)
        half = 0.5 * self.config.heading_smoothing_m
        dt = max(t - self._last_t, 0.0)
        self._last_t = t
        for h in self.hypotheses:
            turn = wrap_pi(h.heading_at(h.s, half) - h.theta)
            h.theta += turn
            e = psi - h.theta  # the DR heading against the path's
            lateral = h.lateral
            lateral.predict(length_m, dt, e, turn, self._noise)
            lane = h.lane
            heading, curvature = self.graph.roughness(lane, half)  # the map's own noise
            heading_var, curvature_var = heading * heading, curvature * curvature
            nis = lateral.update(length_m, t, e, turn, self.graph.is_junction(lane),
                                 self._noise, heading_var)
            h.history.append((h.matcher.x, h.matcher.y, h.theta))
            if length_m > 0.0:
                h.cost += length_m * self._misfit(h, d, psi, heading_var, curvature_var) + nis
        self._trim_history(d)
        self._prune()
        margin = self._update_commitment()
        self.branch_log.append((t, d, self.best_lane, self.committed_lane, self.committed_road,
                                len(self.hypotheses), margin))

    def _misfit(self, h: Hypothesis, d: float, psi: float, heading_var: float,
                curvature_var: float) -> float:
        """The batch's squared, normalized residuals per metre [1/m] (see the module), each
        standard deviation widened by the map's own noise on the lane (``heading_var`` [rad²],
        ``curvature_var`` [1/m²])."""
        cfg = self.config
        j = bisect.bisect_left(self._dr_distance, d - cfg.branch_window_m)
        j = min(j, len(self._dr) - 1)
        psi_j = self._dr[j][3]
        theta_j = h.history[j][2]
        r_psi = (psi - psi_j) - (h.theta - theta_j)
        # curvature: the same over the last CURVATURE_WINDOW_M, per metre
        i = bisect.bisect_left(self._dr_distance, d - CURVATURE_WINDOW_M)
        i = min(i, len(self._dr) - 1)
        span = d - self._dr_distance[i]
        misfit = r_psi * r_psi / (cfg.branch_heading_std_rad ** 2 + 2.0 * heading_var)
        if span > 0.5 * CURVATURE_WINDOW_M:
            old = self._dr[i]
            turn = h.theta - h.history[i][2]
            r_kappa = ((psi - old[3]) - turn) / span
            misfit += min(r_kappa * r_kappa / (cfg.branch_curvature_std ** 2 + curvature_var),
                          cfg.branch_curvature_cap)
            if self._use_steering:  # the steering's curvature against the path's, likewise
                r_steer = ((self._steer_psi - old[4]) - turn) / span
                misfit += min(r_steer * r_steer
                              / (cfg.branch_steering_curvature_std ** 2 + curvature_var),
                              cfg.branch_curvature_cap)
        return misfit

    def _trim_history(self, d: float) -> None:
        """Forget DR states older than the window (keeping one before it)."""
        keep = max(self.config.branch_window_m, CURVATURE_WINDOW_M)
        j = bisect.bisect_left(self._dr_distance, d - keep) - 1
        if j > 64:  # trim in chunks: the lists are copied on forks
            del self._dr[:j], self._dr_distance[:j]
            for h in self.hypotheses:
                del h.history[:j]

    # ------------------------------------------------------------------ hypotheses

    def _starting_hypotheses(self, psi0: float) -> list[Hypothesis]:
        cfg = self.config
        found = [(distance, abs(wrap_pi(heading - psi0)), i)
                 for distance, heading, i in nearest_on_lanes(self.lanes, 0.0, 0.0)]
        if not found:
            return []
        nearest = min(found)[2]
        out = []
        for distance, gap, i in found:
            if i != nearest and (distance > cfg.branch_start_radius_m
                                 or gap > START_HEADING_TOLERANCE_RAD):
                continue
            h = started(i, self.lanes[i], 0.0, 0.0, (distance / cfg.branch_start_std_m) ** 2)
            th = h.heading_at(h.s, 0.5 * cfg.heading_smoothing_m)
            # the fix (the origin) across the lane from its matched point, left positive; the
            # DR heading's error: its misalignment with the lane
            n0 = h.matcher.x * math.sin(th) - h.matcher.y * math.cos(th)
            h.lateral = LaneKeepingFilter.started(
                n0, wrap_pi(psi0 - th), cfg.branch_start_std_m ** 2,
                cfg.branch_heading_error_std_rad ** 2,
                math.radians(cfg.branch_gyro_bias_std_dps) ** 2)
            out.append(h)
        out.sort(key=lambda h: h.cost)
        return out

    def _grow(self, length_m: float) -> None:
        """Extend every path with less than the batch plus :data:`GROW_AHEAD_M` ahead by its
        last lane's successors (one hypothesis per successor)."""
        grown: list[Hypothesis] = []
        pending = list(self.hypotheses)
        while pending:
            h = pending.pop(0)
            nxt = self.graph.successors[h.lanes[-1]]
            if h.remaining_m >= length_m + GROW_AHEAD_M or not nxt or len(h.lanes) > 10_000:
                grown.append(h)
                continue
            pending[:0] = [extended(h, j, self.lanes[j]) for j in nxt]
        self.hypotheses = grown

    def _spawn_lane_changes(self, d: float, t: float) -> None:
        """Every ``lane_change_spacing_m``, each hypothesis on a lane with neighbours (not
        itself changing lane, its offset settled) spawns one on each neighbour, its filter
        starting beside the new lane, in transition (a lane change may start anywhere: a wrong
        one is pruned once the car fails to make the move, a duplicate of an earlier one at
        once)."""
        cfg = self.config
        children = []
        # a child costing more than the prune margin above the best would go at once
        worst = min(h.cost for h in self.hypotheses) + cfg.branch_prune_cost - cfg.lane_change_cost
        for h in self.hypotheses:
            if (h.cost > worst or d - h.last_lane_change_m < cfg.lane_change_spacing_m
                    or h.lateral.in_transition or h.lateral.p[0] > SETTLED_VAR_M2):
                continue
            neighbours = self.graph.neighbours_of(h.lane)
            if not neighbours:
                continue
            h.last_lane_change_m = d
            children += [changed_lane(h, j, self.lanes[j], cfg.lane_change_cost, d, t)
                         for j in neighbours if self.lanes[j] is not None]
        if children:
            self.hypotheses.extend(children)
            self._grow(0.0)

    def _prune(self) -> None:
        cfg = self.config
        hyps = sorted(self.hypotheses, key=lambda h: h.cost)
        floor = hyps[0].cost
        kept: list[Hypothesis] = []
        seen: set = set()
        for h in hyps:
            if h.cost - floor > cfg.branch_prune_cost:
                break
            k = h.lane_position()
            # the same lanes ahead, at the same place, with the car at the same offset and
            # (not) changing lane: the same hypothesis
            key = (tuple(h.lanes[k:]), round(h.s - (h.lane_end_m[k - 1] if k else 0.0)),
                   h.lateral.in_transition, round(h.lateral.n))
            if key in seen:
                continue
            seen.add(key)
            kept.append(h)
            if len(kept) >= cfg.branch_max_hypotheses:
                break
        self.hypotheses = kept

    def _update_commitment(self) -> float:
        """Set ``committed_lane`` and ``committed_road``; the cost margin to the cheapest rival
        on another lane (inf without one)."""
        graph, best = self.graph, self.best
        best_lane = best.lane
        best_road = graph.road_of(best_lane)
        rival_lane = rival_road = math.inf
        for h in self.hypotheses[1:]:
            lane = h.lane
            if lane != best_lane:
                rival_lane = min(rival_lane, h.cost)
                if graph.road_of(lane) != best_road:
                    rival_road = min(rival_road, h.cost)
        threshold = self.config.branch_commit_cost
        margin = rival_lane - best.cost
        self.committed_lane = graph.lane_ids[best_lane] if margin >= threshold else ""
        self.committed_road = best_road if rival_road - best.cost >= threshold else ""
        return margin

    def branch_columns(self) -> dict[str, np.ndarray]:
        """:attr:`branch_log` as arrays, one per :data:`BRANCH_LOG_FIELDS`."""
        return branch_log_columns(self.branch_log)


def branch_log_columns(log: list[tuple]) -> dict[str, np.ndarray]:
    """A branch log (one tuple of :data:`BRANCH_LOG_FIELDS` per batch end) as arrays."""
    n = len(BRANCH_LOG_FIELDS)
    cols = list(zip(*log, strict=True)) if log else [()] * n
    kinds = (float, float, object, object, object, int, float)
    return {name: np.array(col, dtype=kind)
            for name, col, kind in zip(BRANCH_LOG_FIELDS, cols, kinds, strict=True)}
