"""The SUMO route-file text of a scenario's traffic: its vehicle types and flows, generated
deterministically (declaration order; flows sorted by their begin time, as SUMO reads a route
file in departure order). The ego's own elements are added by :mod:`sim.world.sumo_driver`."""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

from sim.errors import ConfigError
from sim.scenario.traffic import Flow, Traffic, VehicleType


def vtype_xml(vtype: VehicleType) -> str:
    """One ``<vType>`` element."""
    attrs = "".join(f' {name}="{value!r}"' for name, value in vtype.attributes)
    return f'  <vType id="{vtype.id}" vClass="{vtype.vclass}"{attrs}/>\n'


def flow_xml(flow: Flow, scale: float = 1.0) -> str:
    """One ``<flow>`` element, its demand times ``scale``: ``vehsPerHour`` (uniform) or
    ``probability`` per second (random arrivals, drawn by SUMO's seeded generator)."""
    vph = flow.vehicles_per_hour * scale
    rate = (f'vehsPerHour="{vph!r}"' if flow.arrivals == "uniform"
            else f'probability="{vph / 3600.0!r}"')
    head = (f'  <flow id="{flow.id}"' + (f' type="{flow.type}"' if flow.type else "")
            + f' begin="{flow.begin_s!r}" end="{flow.end_s!r}" {rate}'
            f' departLane="{flow.depart_lane}" departSpeed="{flow.depart_speed}"')
    if not flow.edges:
        return f"{head} from={quoteattr(flow.route_from)} to={quoteattr(flow.route_to)}/>\n"
    return f"{head}>\n    <route edges={quoteattr(' '.join(flow.edges))}/>\n  </flow>\n"


def traffic_elements(traffic: Traffic) -> tuple[str, list[tuple[float, str]]]:
    """(the vType elements, [(begin [s], flow element)]) of ``traffic``, in declaration order,
    the demand scaled by ``traffic.scale`` here rather than by SUMO's ``--scale``, which would
    scale the ego away too; a flow scaled to 0 is left out."""
    types = "".join(vtype_xml(v) for v in traffic.vtypes)
    if traffic.scale == 0.0:
        return types, []
    return types, [(f.begin_s, flow_xml(f, traffic.scale)) for f in traffic.flows]


def check_flow_routes(net_file: Path, traffic: Traffic) -> None:
    """Every flow's route exists in the built net: known edges, each connected to the next
    (``edges``), or a path from ``from`` to ``to``; else a :class:`ConfigError` naming the
    file and flow that declared it (rather than SUMO's error at its first vehicle)."""
    from sim.scenario.lane_map import read_net

    if not traffic.flows:
        return
    net = read_net(net_file)
    for flow in traffic.flows:
        named = flow.edges or (flow.route_from, flow.route_to)
        keys = ([f"edges[{i}]" for i in range(len(named))] if flow.edges else ["from", "to"])
        for key, edge_id in zip(keys, named, strict=True):
            if edge_id.startswith(":") or not net.hasEdge(edge_id):
                raise ConfigError(flow.source, f"{flow.field}.{key}",
                                  f"no edge {edge_id!r} in the net")
        if flow.edges:
            for i in range(1, len(flow.edges)):
                after = {e.getID() for e in net.getEdge(flow.edges[i - 1]).getOutgoing()}
                if flow.edges[i] not in after:
                    raise ConfigError(flow.source, f"{flow.field}.edges[{i}]",
                                      f"edge {flow.edges[i]!r} does not follow "
                                      f"{flow.edges[i - 1]!r} in the net")
        else:
            path, _cost = net.getShortestPath(net.getEdge(flow.route_from),
                                              net.getEdge(flow.route_to))
            if not path:
                raise ConfigError(flow.source, f"{flow.field}.to", f"edge {flow.route_to!r} "
                                  f"cannot be reached from {flow.route_from!r}")
