"""The branch localizer: multi-hypothesis arc-length matching on the lane graph
(:class:`BranchEstimator`). On a known route its graph is the route's lane alone and it places
the same points as the paper's :class:`ArcLengthLocalizer`; with ``route = "unknown"`` it carries
every branch the car may have taken and reports which it committed to."""

from __future__ import annotations

from localizer.branch_estimator import BranchEstimator
from localizer.online_localizer import OnlineLocalizer


class BranchLocalizer(OnlineLocalizer):
    """Online DR + multi-hypothesis arc-length matching on a lane graph.

    Constructor ``(lane_map_lat, lane_map_lon, config, lane_graph)``; online API: see
    :class:`OnlineLocalizer`; ``committed_lane``, ``best_lane``, ``branch_log``, ``hypotheses``
    read through to the :class:`BranchEstimator`.
    """

    estimator_class = BranchEstimator
    description = "arc length on every branch of the lane graph, scored by heading and offset"
