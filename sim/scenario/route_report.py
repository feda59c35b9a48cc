"""What ``arcloc route`` (and ``check -v``) shows of a route on its built net: the edge path, each
lane's [start, end] in route metres (junction lanes marked), the bends with their tightest radius
and the safe speed there, and a suggested maneuver window, outage start and run end — each also
written as a position reference."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from sim.scenario.built_route import BuiltRoute
from sim.scenario.curvature import SAFE_LATERAL_ACCEL_MPS2, Bend, curvature_along, find_bends

OUTAGE_LEAD_M = 50.0       # [m] the outage starts this far before the maneuver (the paper: 40-50)
RUN_AFTER_MANEUVER_M = 120.0  # [m] check wants >= 100 m after the maneuver
MIN_FIXES_M = 20.0         # [m] GPS before the outage, after departure, at the least
MPS_TO_MPH = 1.0 / 0.44704


@dataclass(frozen=True)
class Suggestion:
    """Suggested maneuver fields [m] (None where the route leaves no room)."""

    maneuver_start_m: float
    maneuver_end_m: float
    outage_start_m: float | None
    run_end_m: float | None
    notes: tuple[str, ...]


def suggest(route: BuiltRoute, bends: list[Bend], depart_pos_m: float) -> Suggestion | None:
    """The maneuver from the first bend's start to the last bend's end, the outage
    :data:`OUTAGE_LEAD_M` before it and the run :data:`RUN_AFTER_MANEUVER_M` after it, within
    the route; None for a route without a bend."""
    if not bends:
        return None
    start, end = round(bends[0].start_m, 1), round(bends[-1].end_m, 1)
    notes = []
    outage: float | None = round(start - OUTAGE_LEAD_M, 1)
    if outage < depart_pos_m + MIN_FIXES_M:
        outage = round(depart_pos_m + MIN_FIXES_M, 1) if start > depart_pos_m + MIN_FIXES_M \
            else None
        notes.append("the first bend is near the departure: a shorter lead before the outage"
                     if outage is not None else "no room for GPS before the first bend: "
                     "lengthen the first edge or depart earlier")
    run_end: float | None = round(end + RUN_AFTER_MANEUVER_M, 1)
    if run_end > route.length_m:
        run_end = round(route.length_m - 0.1, 1)
        if run_end < end + 100.0:
            notes.append(f"the route ends {route.length_m - end:.0f} m after the last bend; "
                         "check wants 100 m: lengthen the last edge")
            run_end = None
    return Suggestion(start, end, outage, run_end, tuple(notes))


def as_reference(route: BuiltRoute, position_m: float) -> str:
    """``position_m`` [m] written relative to the nearest junction anchor (or the route's
    start), in the grammar of :mod:`sim.scenario.position_reference`."""
    anchors = [(f"junction {j.node_id}", j.start_m) for j in route.junctions] + [
        (f"junction {j.node_id} end", j.end_m) for j in route.junctions if j.end_m > j.start_m]
    anchors.append(("route start", 0.0))
    name, at = min(anchors, key=lambda a: abs(position_m - a[1]))
    offset = position_m - at
    if abs(offset) < 0.05:
        return name
    return f"{name} {'+' if offset > 0 else '-'} {abs(offset):.1f}"


def route_report(route: BuiltRoute, depart_pos_m: float,
                 lateral_accel_mps2: float = SAFE_LATERAL_ACCEL_MPS2) -> dict[str, Any]:
    """The report as plain data (the ``--json`` output)."""
    s, kappa = curvature_along(route.chain.xy)
    bends = find_bends(s, kappa)
    suggestion = suggest(route, bends, depart_pos_m)
    out = route.as_dict()
    out["depart_pos_m"] = depart_pos_m
    out["lateral_accel_mps2"] = lateral_accel_mps2
    out["curvature"] = {"spacing_m": float(s[1] - s[0]) if len(s) > 1 else 1.0,
                        "position_m": [round(float(v), 3) for v in s],
                        "curvature_per_m": [round(float(v), 6) for v in kappa]}
    out["bends"] = [{
        "direction": b.direction, "start_m": round(b.start_m, 1), "end_m": round(b.end_m, 1),
        "turn_deg": round(b.turn_deg, 1), "min_radius_m": round(b.min_radius_m, 2),
        "tightest_at_m": round(b.tightest_at_m, 1),
        "tightest_lane": route.lane_at(b.tightest_at_m).lane_id,
        "safe_speed_mps": round(b.safe_speed_mps(lateral_accel_mps2), 2),
    } for b in bends]
    if suggestion is None:
        out["suggestion"] = None
    else:
        fields = {"maneuver.start_m": suggestion.maneuver_start_m,
                  "maneuver.end_m": suggestion.maneuver_end_m,
                  "outage.start_m": suggestion.outage_start_m,
                  "run.end_m": suggestion.run_end_m}
        out["suggestion"] = {
            "fields": fields,
            "references": {k: (as_reference(route, v) if v is not None else None)
                           for k, v in fields.items()},
            "notes": list(suggestion.notes)}
    return out


def format_report(name: str, report: dict[str, Any]) -> str:
    """The report as text for the terminal."""
    lanes = report["lanes"]
    width = max(len(ln["id"]) for ln in lanes)
    lines = [f"{name}: {' -> '.join(report['edges'])} ({len(report['edges'])} edges, "
             f"{len(lanes)} lanes, {report['length_m']:.2f} m)",
             "lanes [start, end] in route metres:"]
    for ln in lanes:
        tag = f"  junction {ln['junction']}" if ln["junction"] else ""
        lines.append(f"  {ln['id']:<{width}}  {ln['start_m']:9.2f} {ln['end_m']:9.2f}{tag}")
    a = report["lateral_accel_mps2"]
    if not report["bends"]:
        lines.append("bends: none (no radius below 1 km turning 5 deg or more)")
    else:
        lines.append(f"bends (curvature over 5 m; safe speed at {a:g} m/s^2 lateral):")
    for b in report["bends"]:
        v = b["safe_speed_mps"]
        lines.append(f"  {b['direction']:<5} {abs(b['turn_deg']):5.1f} deg "
                     f"[{b['start_m']:.1f}, {b['end_m']:.1f}] m, tightest R {b['min_radius_m']:.1f}"
                     f" m at {b['tightest_at_m']:.1f} m ({b['tightest_lane']}): safe "
                     f"{v:.1f} m/s ({v * MPS_TO_MPH:.0f} mph)")
    sug = report["suggestion"]
    if sug:
        lines.append("suggested (number | by reference):")
        for key, value in sug["fields"].items():
            if value is None:
                continue
            lines.append(f"  {key:<16} = {value:<8g} | \"{sug['references'][key]}\"")
        lines += [f"  note: {n}" for n in sug["notes"]]
    return "\n".join(lines)

