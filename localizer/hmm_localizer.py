"""The peer baseline: HMM map matching (leuvenmapmatching's DistanceMatcher) of the dead
reckoning onto the lane graph, causal: at each new observation the lattice is extended
(``match(..., expand=True)``) and the estimate is the best state at that observation, never a
later Viterbi back-trace.

Observations are the DR positions at ``HMM_OBSERVATION_PERIOD_S`` (10 Hz), taken at batch ends;
the map is every lane of the graph, its vertices the HMM's nodes, each lane's end joined to its
successors' starts. Between observations the estimate carries on as DR from the last matched
point (a batch estimator returning no point). Needs the optional extra: ``pip install
'arcloc[peers]'``.
"""

from __future__ import annotations

import logging
import math
from typing import NamedTuple

import numpy as np

from localizer.config import LocalizerConfig
from localizer.estimator import BatchEnds
from localizer.lane_graph import LaneGraph, local_lanes
from localizer.online_localizer import OnlineLocalizer
from localizer.outage_start import OutageStart

HMM_OBSERVATION_PERIOD_S = 0.1
"""One observation every this long [s] (10 Hz)."""
HMM_OBS_NOISE_M = 3.0
"""Standard deviation of an observation (the DR position) from the lane [m]."""
HMM_MAX_DIST_M = 30.0
"""States farther than this from an observation are not considered [m]."""
HMM_LATTICE_WIDTH = 10
"""States kept per observation [-]."""
HMM_HEADING_PRIOR_M = 10.0
"""The first observation lies this far behind the last fix along ψ0 [m]."""
HMM_NODE_SPACING_M = 5.0
"""Lanes are resampled to nodes at most this far apart: the matcher finds its candidate states
through nodes near the observation [m]."""
END_OF_MAP_TOLERANCE_M = 0.01
"""The matched point this close to the end of a dead-end lane is the end of the map [m]."""
PEERS_EXTRA = "pip install 'arcloc[peers]'"


def require_leuvenmapmatching() -> None:
    """ImportError with the extra to install if leuvenmapmatching is missing."""
    try:
        import leuvenmapmatching  # noqa: F401
    except ImportError:
        raise ImportError(f"the hmm localizer needs leuvenmapmatching: {PEERS_EXTRA}") from None


class HmmState(NamedTuple):
    """:attr:`HmmEstimator.matcher`: x, y [m], the best state's node, and the arc-length
    matcher's end-of-map fields (never set)."""

    x: float
    y: float
    segment_index: int
    end_of_map: bool
    leftover_beyond_end_m: float


def densified(xy: np.ndarray, spacing_m: float) -> np.ndarray:
    """The polyline ``xy`` [m] with points inserted so that no segment exceeds ``spacing_m``
    [m] (its own vertices kept)."""
    out = [xy[:1]]
    for a, b in zip(xy[:-1], xy[1:], strict=True):
        n = max(1, math.ceil(math.dist(a, b) / spacing_m))
        u = np.arange(1, n + 1)[:, None] / n
        out.append(a + u * (b - a))
    return np.vstack(out)


class HmmEstimator:
    """Causal HMM map matching on a lane graph (a batch estimator); ``branch_log`` and
    ``branch_columns`` as :class:`~localizer.branch_estimator.BranchEstimator`'s (its best
    state's lane is also its committed lane: an HMM has no notion of ambiguity)."""

    batched = True
    uses_odometer = False
    uses_graph = True

    def __init__(self, config: LocalizerConfig, graph: LaneGraph) -> None:
        require_leuvenmapmatching()
        self.config = config
        self.graph = graph
        self.end_of_map = False
        self.branch_log: list[tuple] = []
        self.best_lane = ""
        self._path: list[tuple[float, float]] = []
        self._last_obs_t = -math.inf
        self._point = (math.nan, math.nan)
        self._node = -1

    def start(self, outage: OutageStart) -> tuple[float, float]:
        from leuvenmapmatching.map.inmem import InMemMap
        from leuvenmapmatching.matcher.distance import DistanceMatcher

        # its note that it searches nodes linearly (no rtree) is not for arcloc's users
        logging.getLogger("be.kuleuven.cs.dtai.mapmatching").setLevel(logging.ERROR)
        lanes = local_lanes(self.graph, outage.tangent_plane)
        hmm_map = InMemMap("lane_graph", use_latlon=False, use_rtree=False, index_edges=True)
        self._lane_of_node: dict[int, int] = {}
        self._dead_ends: dict[int, tuple[float, float]] = {}  # node -> its (x, y) [m]
        ends: dict[int, tuple[int, int]] = {}  # lane -> (first node, last node)
        node = 0
        for i, lane in enumerate(lanes):
            if lane is None:
                continue
            first = node
            for x, y in densified(lane.xy, HMM_NODE_SPACING_M).tolist():
                hmm_map.add_node(node, (y, x))
                self._lane_of_node[node] = i
                if node > first:
                    hmm_map.add_edge(node - 1, node)
                node += 1
            ends[i] = (first, node - 1)
            if not self.graph.successors[i]:  # a dead end: past it the map ends
                self._dead_ends[node - 1] = (float(lane.xy[-1, 0]), float(lane.xy[-1, 1]))
        for i, (_first_i, last_i) in ends.items():
            for j in self.graph.successors[i]:
                if j not in ends:
                    continue
                first_j = ends[j][0]
                gap = math.dist(lanes[i].xy[-1], lanes[j].xy[0])  # densified keeps the ends
                # a shared end point: join the lane's last segment to the successor instead
                hmm_map.add_edge(last_i - 1 if gap < 1e-3 else last_i, first_j)
        self._matcher = DistanceMatcher(hmm_map, max_dist=HMM_MAX_DIST_M,
                                        obs_noise=HMM_OBS_NOISE_M, non_emitting_states=True,
                                        max_lattice_width=HMM_LATTICE_WIDTH)
        # the direction of travel, as the last two fixes give it: an observation behind the
        # last fix along ψ0 (else the first state may be a lane of the other direction)
        back = HMM_HEADING_PRIOR_M
        self._path.append((-back * math.sin(outage.heading_rad),
                           -back * math.cos(outage.heading_rad)))
        self._matcher.match(list(self._path))
        self._observe(outage.t, 0.0, 0.0)
        return self._point if math.isfinite(self._point[0]) else outage.first_point

    def place(self, start_m: float, ends: BatchEnds
              ) -> tuple[list[float | None], list[float | None], list[bool]]:
        """A matched point at each batch end that brings an observation (None elsewhere)."""
        xs: list[float | None] = []
        ys: list[float | None] = []
        past: list[bool] = []
        for t, x, y, d in zip(ends.t, ends.x, ends.y, ends.distance_m, strict=True):
            point = None
            was_past = self.end_of_map  # past the map's end the DR carries on, as the paper's
            if t - self._last_obs_t >= HMM_OBSERVATION_PERIOD_S - 1e-9:
                point = self._observe(t, x, y)
            if was_past:
                point = None
            self.branch_log.append((t, d, self.best_lane, self.best_lane, self._road(),
                                    len(self._path), math.nan))
            xs.append(None if point is None else point[0])
            ys.append(None if point is None else point[1])
            past.append(self.end_of_map)
        return xs, ys, past

    @property
    def matcher(self) -> HmmState:
        """The matched state as the arc-length matcher's attributes read (for the checks that
        compare localizers' states): the last matched point, the best state's node."""
        return HmmState(*self._point, self._node, self.end_of_map, 0.0)

    def lookahead(self, s_m: float) -> tuple[float, float]:
        """The last matched point (the HMM does not walk along the map)."""
        return self._point

    def _observe(self, t: float, x: float, y: float) -> tuple[float, float] | None:
        """Add the observation (x, y) [m]; the best state's point there, None if none."""
        self._last_obs_t = t
        self._path.append((y, x))
        # a copy each time: the matcher keeps the list it is given and extends its lattice only
        # when the new path is longer than that one
        self._matcher.match(list(self._path), expand=True)
        column = self._matcher.lattice.get(len(self._path) - 1)
        best = None
        if column is not None:
            for m in column.values_all():
                if not m.stop and (best is None or m.logprob > best.logprob):
                    best = m
        if best is None:
            return None
        py, px = best.edge_m.pi
        self._point = (float(px), float(py))
        self._node = best.edge_m.l1
        end = self._dead_ends.get(best.edge_m.l2 if best.edge_m.l2 is not None else -1)
        if end is not None and math.dist(end, self._point) < END_OF_MAP_TOLERANCE_M:
            self.end_of_map = True  # matched onto the end of a lane that leads nowhere
        lane = self._lane_of_node.get(best.edge_m.l1)
        self.best_lane = self.graph.lane_ids[lane] if lane is not None else ""
        return self._point

    def _road(self) -> str:
        if not self.best_lane:
            return ""
        return self.graph.road_of(self.graph.index(self.best_lane))

    def branch_columns(self) -> dict[str, np.ndarray]:
        from localizer.branch_estimator import branch_log_columns

        return branch_log_columns(self.branch_log)


class HmmLocalizer(OnlineLocalizer):
    """Online DR + causal HMM map matching (leuvenmapmatching) on the lane graph: the peer
    baseline. Constructor ``(lane_map_lat, lane_map_lon, config, lane_graph)``."""

    estimator_class = HmmEstimator
    description = "peer: causal HMM map matching of the DR track (leuvenmapmatching, .[peers])"
