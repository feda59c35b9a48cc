"""``[maneuver] lane_change = {at_m, to_lane, length_m}``: the driver changes from the route's
lane to another lane of the same edge (the path: :mod:`sim.world.lane_change`); the truth's
lane is the target lane from half way on (:func:`lanes_with_change`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sim.errors import ConfigError
from sim.scenario.lane_map import LaneChain, read_net


@dataclass(frozen=True)
class LaneChange:
    """``[maneuver] lane_change``: where, to which lane, over how long."""

    at_m: float        # [m] route position where the lateral move begins
    to_lane: int       # [-] lane index on the same edge (0 = rightmost)
    length_m: float    # [m] of travel over which it is made

    @property
    def middle_m(self) -> float:
        """Route position half way through, where the truth's lane becomes ``to_lane`` [m]."""
        return self.at_m + 0.5 * self.length_m


def lanes_with_change(lane_ids: tuple[str, ...], lane_start_m: tuple[float, ...],
                      change: LaneChange) -> tuple[tuple[str, ...], tuple[float, ...]]:
    """The truth's lanes and where each begins [m]: the chain's, the lane holding the change's
    middle split there into the target lane (``<edge>_<to_lane>``, SUMO's lane id)."""
    k = int(np.searchsorted(np.asarray(lane_start_m), change.middle_m, side="right")) - 1
    edge = lane_ids[k].rsplit("_", 1)[0]
    ids = (*lane_ids[:k + 1], f"{edge}_{change.to_lane}", *lane_ids[k + 1:])
    starts = (*lane_start_m[:k + 1], change.middle_m, *lane_start_m[k + 1:])
    return ids, starts


def lane_change_shift(net_file: Path, chain: LaneChain, change: LaneChange, run_end_m: float,
                      source: str | Path) -> float:
    """The lateral shift of the change [m] (left positive: SUMO numbers lanes from the right),
    from the lane widths of the net. The change and the rest of the run must lie on one normal
    lane of the chain whose edge has lane ``to_lane``; otherwise a :class:`ConfigError`."""
    starts = np.asarray(chain.lane_start_m)
    k = int(np.searchsorted(starts, change.at_m, side="right")) - 1
    field = "maneuver.lane_change"
    if k + 1 < len(starts) and starts[k + 1] < run_end_m:
        raise ConfigError(source, f"{field}.at_m", "the lane change and the rest of the run "
                          f"must lie on one lane; lane {chain.lane_ids[k]} ends at "
                          f"{starts[k + 1]:.1f} m")
    net = read_net(net_file)
    lane = net.getLane(chain.lane_ids[k])
    edge = lane.getEdge()
    if edge.getFunction() == "internal" or change.to_lane >= edge.getLaneNumber():
        raise ConfigError(source, f"{field}.to_lane", f"edge {edge.getID()!r} has lanes "
                          f"0..{edge.getLaneNumber() - 1}, got {change.to_lane}")
    target = edge.getLane(change.to_lane)
    lanes_between = change.to_lane - lane.getIndex()
    return lanes_between * 0.5 * (lane.getWidth() + target.getWidth()) if abs(
        lanes_between) == 1 else lanes_between * float(np.mean([ln.getWidth() for ln in
                                                                edge.getLanes()]))
