"""Route positions by reference: a maneuver field may name a point of the built net instead of a
hand-measured number, so editing the net moves the positions with it.

Grammar (whitespace between the words; the offset's sign needs a space before it, because ids
may hold ``-``)::

    junction <node id> [start|end] [+|- <metres>]   where the route enters / leaves the junction
    lane <lane id> [start|end] [+|- <metres>]       a lane of the route's lane chain
    edge <edge id> [start|end] [+|- <metres>]       the chain's lane on that edge of the route
    route start|end [+|- <metres>]                  the first lane's start, the last lane's end

``start`` is the default anchor. A junction starts at the end of the lane arriving at it and
ends at the start of the lane leaving it (the junction lanes lie between). Resolved to route
metres [m] on the built net (:class:`~sim.scenario.built_route.BuiltRoute`).
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim.errors import ArclocError, ConfigError
from sim.scenario.built_route import BuiltRoute
from sim.scenario.toml_table import Table, check_number

_REFERENCE = re.compile(
    r"^\s*(?P<kind>junction|lane|edge)\s+(?P<id>\S+)(?:\s+(?P<anchor>start|end))?"
    r"(?:\s+(?P<sign>[+-])\s*(?P<offset>\d+(?:\.\d*)?(?:[eE][-+]?\d+)?))?\s*$"
    r"|^\s*(?P<route>route)\s+(?P<route_anchor>start|end)"
    r"(?:\s+(?P<route_sign>[+-])\s*(?P<route_offset>\d+(?:\.\d*)?(?:[eE][-+]?\d+)?))?\s*$")
GRAMMAR = ('"junction <id> [start|end] [+|- <m>]", "lane <id> [start|end] [+|- <m>]", '
           '"edge <id> [start|end] [+|- <m>]" or "route start|end [+|- <m>]"')


@dataclass(frozen=True)
class Reference:
    """A parsed position reference."""

    kind: str        # junction | lane | edge | route
    target: str      # the id ("" for route)
    anchor: str      # start | end
    offset_m: float  # [m] added to the anchor


def parse_reference(text: str) -> Reference:
    """Parse ``text``; a :class:`ValueError` says what the grammar is."""
    m = _REFERENCE.match(text)
    if not m:
        raise ValueError(f"{text!r} is not a number nor a position reference ({GRAMMAR})")
    if m.group("route"):
        sign, offset = m.group("route_sign"), m.group("route_offset")
        kind, target, anchor = "route", "", m.group("route_anchor")
    else:
        sign, offset = m.group("sign"), m.group("offset")
        kind, target, anchor = m.group("kind"), m.group("id"), m.group("anchor") or "start"
    value = float(offset) if offset else 0.0
    return Reference(kind, target, anchor, -value if sign == "-" else value)


def resolve_reference(ref: Reference, route: BuiltRoute) -> float:
    """The route position [m] of ``ref`` on ``route``; a :class:`ValueError` names what is
    unknown and the nearest candidates (the net is read only to tell those apart)."""
    if ref.kind == "route":
        base = 0.0 if ref.anchor == "start" else route.length_m
        return base + ref.offset_m
    if ref.kind == "junction":
        passed = [j for j in route.junctions if j.node_id == ref.target]
        if not passed:
            raise ValueError(_unknown_junction(ref.target, route))
        if len(passed) > 1:
            raise ValueError(f"the route passes junction {ref.target!r} {len(passed)} times; "
                             "name a lane instead")
        junction = passed[0]
        return (junction.start_m if ref.anchor == "start" else junction.end_m) + ref.offset_m
    if ref.kind == "lane":
        lanes = [ln for ln in route.lanes if ln.lane_id == ref.target]
    else:
        lanes = [ln for ln in route.lanes if not ln.junction
                 and ln.lane_id.rsplit("_", 1)[0] == ref.target]
    if not lanes:
        raise ValueError(_unknown_lane_or_edge(ref.kind, ref.target, route))
    lane = lanes[0]
    return (lane.start_m if ref.anchor == "start" else lane.end_m) + ref.offset_m


def _net_of(route: BuiltRoute) -> Any | None:
    """The route's net, for the candidates of an error message; None if it cannot be read
    (the message then names the route's own junctions, lanes and edges only)."""
    from sim.scenario.lane_map import read_net

    try:
        return read_net(route.net_file)
    except (OSError, ValueError, SyntaxError):
        return None


def _unknown_junction(node_id: str, route: BuiltRoute) -> str:
    net = _net_of(route)
    on_route = [j.node_id for j in route.junctions]
    if net is None:
        return (f"no junction {node_id!r} on the route" + _nearest(node_id, on_route)
                + f"; it passes {', '.join(on_route) or 'no junction'}")
    if not net.hasNode(node_id):
        return (f"no junction {node_id!r} in the net"
                + _nearest(node_id, on_route + [n.getID() for n in net.getNodes()])
                + f"; the route passes {', '.join(on_route) or 'no junction'}")
    return (f"junction {node_id!r} is not passed by the route; it passes "
            f"{', '.join(on_route) or 'no junction'}")


def _unknown_lane_or_edge(kind: str, target: str, route: BuiltRoute) -> str:
    net = _net_of(route)
    ids = [ln.lane_id for ln in route.lanes] if kind == "lane" else list(route.edges)
    exists = net is not None and (_has_lane(net, target) if kind == "lane"
                                  else net.hasEdge(target))
    if exists:
        return f"{kind} {target!r} is not on the route; its {kind}s: {', '.join(ids)}"
    return (f"no {kind} {target!r} in the net" + _nearest(target, ids)
            + f"; the route's {kind}s: {', '.join(ids)}")


def _has_lane(net: Any, lane_id: str) -> bool:
    try:
        net.getLane(lane_id)
    except (KeyError, IndexError, ValueError):
        return False
    return True


def _nearest(name: str, candidates: list[str]) -> str:
    by_lower = {c.lower(): c for c in reversed(list(dict.fromkeys(candidates)))}
    close = difflib.get_close_matches(name.lower(), list(by_lower), n=3, cutoff=0.4)
    return f"; nearest: {', '.join(by_lower[c] for c in close)}" if close else ""


Resolve = Callable[[str, str], float]
"""``resolve(text, field)`` -> route position [m], or a ConfigError naming the field."""


class PositionResolver:
    """Resolves references of one maneuver file; builds the net only when a first reference
    needs it (a file of numbers never does)."""

    def __init__(self, build: Callable[[], BuiltRoute], source: str | Path) -> None:
        self._build = build
        self._route: BuiltRoute | None = None
        self.source = source

    @property
    def route(self) -> BuiltRoute:
        if self._route is None:
            self._route = self._build()
        return self._route

    def __call__(self, text: str, field: str) -> float:
        try:
            ref = parse_reference(text)
        except ValueError as exc:
            raise ConfigError(self.source, field, str(exc)) from None
        try:
            route = self.route
        except ConfigError:
            raise
        except ArclocError as exc:  # netconvert rejected the sources
            raise ConfigError(self.source, field, f"{text!r} needs the built net: {exc}") \
                from None
        try:
            return resolve_reference(ref, route)
        except ValueError as exc:
            raise ConfigError(self.source, field, f"{text!r}: {exc}") from None


def read_position(table: Table, key: str, resolve: Resolve | None, default: Any = ...,
                  **bounds: Any) -> float:
    """A route position [m]: a number (validated as :meth:`Table.number` does) or a reference
    resolved by ``resolve``, then held to the same bounds."""
    raw = table.take([key]).get(key)
    if isinstance(raw, str) and resolve is not None:
        value = resolve(raw, table.field(key))
        return check_number(value, table.error, key, **bounds)
    if default is ...:
        return table.number(key, **bounds)
    return table.number(key, default, **bounds)


def read_position_list(table: Table, key: str, resolve: Resolve | None,
                       **bounds: Any) -> list[float]:
    """A list of route positions [m], numbers or references (see :func:`read_position`)."""
    raw = table.take([key]).get(key)
    if resolve is None or not isinstance(raw, list) or not any(isinstance(v, str) for v in raw):
        return table.number_list(key, **bounds)
    if len(raw) < bounds.get("min_length", 0):
        return table.number_list(key, **bounds)  # its error
    out = []
    for i, value in enumerate(raw):
        field = f"{key}[{i}]"
        if isinstance(value, str):
            value = resolve(value, table.field(field))
        out.append(check_number(value, lambda _k, m, f=field: table.error(f, m), key,
                                minimum=bounds.get("minimum"), maximum=bounds.get("maximum"),
                                unit=bounds.get("unit", "")))
    return out
