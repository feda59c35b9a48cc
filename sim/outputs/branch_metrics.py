"""Branch choice over the outage, for a localizer matching on the lane graph (route unknown):
did it leave on the right lane, how far past the fork it committed to the true branch for good,
how far it drove on a wrong branch, and the share of its estimates on the true lane.

The truth's lane at an instant is the lane of the route's chain at its route position (rear
axle); an estimate's lane counts as true when it is that lane or the chain's lane just before
or after it (the matched point is a metre or so off along the track at a lane boundary).
"""

from __future__ import annotations

import math

import numpy as np

BRANCH_METRICS = ("exit_correct", "commit_distance_m", "wrong_branch_distance_m",
                  "true_lane_share")
"""Names of the metrics (reported as ``<estimate>_<name>``): exit correct [0/1] (the best
hypothesis on the true lane at the outage's end), commit distance [m] (route position past the
fork at which the committed road — the branch — became, for good, the true one; NaN if it never
did), wrong
branch distance [m] (travel while the best hypothesis was on a lane off the route), true lane
share [-] (batch ends whose best lane is the true one; the chain's lane before or after it
counts within :data:`BOUNDARY_TOLERANCE_M` of their boundary)."""


def chain_positions(chain_lane_ids: tuple[str, ...], lane_ids: np.ndarray) -> np.ndarray:
    """Each lane id's index in the chain, -1 for a lane off the route."""
    where = {lane: k for k, lane in enumerate(chain_lane_ids)}
    return np.array([where.get(lane, -1) for lane in lane_ids], dtype=np.int64)


BOUNDARY_TOLERANCE_M = 3.0
"""An estimate on the chain's lane before or after the truth's counts as on the true lane
within this distance of their boundary [m] (along-track error at a lane boundary)."""


def on_true_lane(best_k: np.ndarray, true_k: np.ndarray, pos: np.ndarray, starts: np.ndarray
                 ) -> np.ndarray:
    """Whether each estimate's chain index ``best_k`` is the truth's ``true_k`` at route
    position ``pos`` [m], or the neighbouring chain lane within :data:`BOUNDARY_TOLERANCE_M`
    of the boundary between them."""
    last = len(starts) - 1
    begin = starts[np.clip(true_k, 0, last)]
    end = np.where(true_k < last, starts[np.clip(true_k + 1, 0, last)], np.inf)
    return (best_k >= 0) & ((best_k == true_k)
                            | ((best_k == true_k + 1) & (end - pos <= BOUNDARY_TOLERANCE_M))
                            | ((best_k == true_k - 1) & (pos - begin <= BOUNDARY_TOLERANCE_M)))


def branch_metrics(log_t: np.ndarray, best_lane: np.ndarray, committed_road: np.ndarray,
                   truth_t: np.ndarray, truth_pos_m: np.ndarray,
                   chain_lane_ids: tuple[str, ...], chain_lane_start_m: tuple[float, ...],
                   chain_roads: tuple[str, ...], fork_m: float) -> dict[str, float]:
    """:data:`BRANCH_METRICS` from the branch log (per batch end: time [s], the best lane id,
    the committed road, "" while ambiguous) against the truth (time [s], route position [m])
    on the route's chain (lane ids, the route position where each begins [m], each lane's
    road); ``fork_m`` [m] is the route position of the first fork in the outage."""
    if log_t.size == 0:
        return {f"{name}": math.nan for name in BRANCH_METRICS}
    pos = np.interp(log_t, truth_t, truth_pos_m)
    true_k = np.searchsorted(np.asarray(chain_lane_start_m), pos, side="right") - 1
    best_k = chain_positions(chain_lane_ids, best_lane)
    on_true = on_true_lane(best_k, true_k, pos, np.asarray(chain_lane_start_m))
    roads = np.asarray(chain_roads, dtype=object)
    last = len(roads) - 1
    committed_true = np.zeros(len(log_t), dtype=bool)
    for offset in (-1, 0, 1):  # the road of the truth's lane, or of the chain's lane beside it
        committed_true |= committed_road == roads[np.clip(true_k + offset, 0, last)]
    travel = np.diff(pos, prepend=pos[0])
    wrong = best_k < 0
    commit = math.nan
    if committed_true[-1]:
        bad = np.flatnonzero(~committed_true)
        k = int(bad[-1]) + 1 if bad.size else 0
        commit = max(0.0, float(pos[k]) - fork_m)
    return {
        "exit_correct": float(on_true[-1]),
        "commit_distance_m": commit,
        "wrong_branch_distance_m": float(np.sum(travel[wrong])),
        "true_lane_share": float(np.mean(on_true)),
    }
