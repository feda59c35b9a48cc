"""The localizers arcloc compares, by name. All share the online API of
:class:`OnlineLocalizer` (constructor ``(lane_map_lat, lane_map_lon, config)``, ``feed_can``,
``feed_gps``, ``feed_can_frames``, ``feed_block``, ``feed``, ``estimate`` and the attributes
``t, phase, dr_x, dr_y, mm_x, mm_y, end_of_map, reference_lat, reference_lon, tangent_plane,
map_xy``) and run on the same signals; plain dead reckoning is the ``dr_x``/``dr_y`` every one
of them carries. A localizer is a module with its estimator and an :class:`OnlineLocalizer`
naming it, plus an entry here."""

from __future__ import annotations

from collections.abc import Sequence

from localizer.arc_length_localizer import ArcLengthLocalizer
from localizer.branch_localizer import BranchLocalizer
from localizer.config import LocalizerConfig
from localizer.heading_profile_localizer import HeadingProfileLocalizer
from localizer.hmm_localizer import HmmLocalizer
from localizer.lane_graph import LaneGraph
from localizer.online_localizer import OnlineLocalizer
from localizer.projection_localizer import ProjectionLocalizer

LOCALIZERS: dict[str, type[OnlineLocalizer]] = {
    "arc_length": ArcLengthLocalizer,
    "heading_profile": HeadingProfileLocalizer,
    "projection": ProjectionLocalizer,
    "branch": BranchLocalizer,
    "hmm": HmmLocalizer,
}
"""Name → class, in table order (the paper's first)."""

PEER_LOCALIZERS = ("hmm",)
"""Peer baselines from other libraries (optional extras): run when named, not by ``all``."""

LOCALIZER_DESCRIPTIONS: dict[str, str] = {name: cls.description for name, cls in LOCALIZERS.items()}
"""Name → one-line description (the class's ``description``)."""


def make_localizer(
    name: str,
    lane_map_lat: Sequence[float],
    lane_map_lon: Sequence[float],
    config: LocalizerConfig | None = None,
    lane_graph: LaneGraph | None = None,
) -> OnlineLocalizer:
    """A new localizer of kind ``name`` (a key of :data:`LOCALIZERS`) for one drive;
    ``lane_graph`` (every lane of the net) is needed with ``config.route = "unknown"``.

    :raises ValueError: for an unknown name (the message lists the known ones).
    """
    try:
        cls = LOCALIZERS[name]
    except KeyError:
        raise ValueError(f"unknown localizer {name!r}; known: {', '.join(LOCALIZERS)}") from None
    return cls(lane_map_lat, lane_map_lon, config, lane_graph)
