"""``check``'s warnings on a route's lane geometry at the maneuver's speeds, each with its
remedy: a junction lane tighter than its speed allows (``arcloc shape`` computes the arc tangent
to both lane ends) and heading kinks at speed (a kink no car can follow: it cuts the corner)."""

from __future__ import annotations

import math

import numpy as np

from sim.scenario.built_route import BuiltRoute
from sim.scenario.junction_arc import tangent_arc

MAX_KINK_CUT_M = 0.05   # [m] how far a car at speed cuts a kink, at most
KINK_CHORD_M = 0.5      # [m] heading measured over this chord on either side of a vertex


def _end(shape: np.ndarray, at_end: bool) -> tuple[np.ndarray, float]:
    a, b = (shape[-2], shape[-1]) if at_end else (shape[0], shape[1])
    return (shape[-1] if at_end else shape[0]), math.atan2(b[1] - a[1], b[0] - a[0])


def junction_lane_warnings(route: BuiltRoute, geometry_name: str, speed_at, s_grid: np.ndarray,
                           kappa: np.ndarray, span: tuple[float, float],
                           limit_mps2: float) -> list[str]:
    """One warning per junction (group of junction lanes between two normal lanes) whose
    lateral acceleration v^2 |kappa| exceeds ``limit_mps2`` [m/s^2] within ``span`` [m]."""
    from sim.scenario.lane_map import read_net

    net = read_net(route.net_file)
    out = []
    lanes = route.lanes
    i = 0
    while i < len(lanes):
        if not lanes[i].junction:
            i += 1
            continue
        j = i
        while j + 1 < len(lanes) and lanes[j + 1].junction:
            j += 1
        start, end = max(lanes[i].start_m, span[0]), min(lanes[j].end_m, span[1])
        mask = (s_grid >= start) & (s_grid <= end)
        if i > 0 and j + 1 < len(lanes) and mask.any():
            s, k = s_grid[mask], np.abs(kappa[mask])
            v = np.array([speed_at(p) for p in s])
            lateral = v**2 * k
            w = int(np.argmax(lateral))
            if lateral[w] > limit_mps2:
                before, after = lanes[i - 1].lane_id, lanes[j + 1].lane_id
                radius = 1.0 / max(k[w], 1e-9)
                remedy = _remedy(net, before, after, geometry_name, limit_mps2)
                out.append(f"junction lane {_lane_at(route, s[w])} "
                           f"(junction {lanes[i].junction}): R {radius:.1f} m at {s[w]:.0f} m "
                           f"taken at {v[w]:.1f} m/s is {lateral[w]:.1f} m/s^2 lateral (> "
                           f"{limit_mps2:g}); {remedy}")
        i = j + 1
    return out


def _lane_at(route: BuiltRoute, position_m: float) -> str:
    return route.lane_at(position_m).lane_id


def _remedy(net, before: str, after: str, geometry_name: str, limit_mps2: float) -> str:
    command = f"`arcloc shape {geometry_name} --from {before} --to {after}`"
    try:
        p0, h0 = _end(np.asarray(net.getLane(before).getShape(), float)[:, :2], True)
        p1, h1 = _end(np.asarray(net.getLane(after).getShape(), float)[:, :2], False)
        arc = tangent_arc(tuple(p0), h0, tuple(p1), h1)
    except ValueError:
        return f"slow down there, or shape the junction lane ({command})"
    safe = math.sqrt(limit_mps2 * arc.radius_m)
    return (f"{command} writes an arc tangent to both lane ends (R {arc.radius_m:.1f} m: "
            f"<= {safe:.1f} m/s), or slow down there")


def kink_warnings(route: BuiltRoute, speed_at, span: tuple[float, float],
                  limit_mps2: float) -> list[str]:
    """Vertices whose heading change (over :data:`KINK_CHORD_M` either side) a car at the
    speed there, turning at ``limit_mps2`` [m/s^2], cuts by more than :data:`MAX_KINK_CUT_M`:
    the cut of an arc of radius v^2/a tangent to both sides is about v^2 theta^2 / (8 a)."""
    xy = route.chain.xy
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    inner = np.arange(1, len(xy) - 1)
    sv = s[inner]
    keep = (sv >= max(span[0], KINK_CHORD_M)) & (sv <= min(span[1], s[-1] - KINK_CHORD_M))
    inner, sv = inner[keep], sv[keep]
    if not len(inner):
        return []

    def at(p):
        return np.column_stack([np.interp(p, s, xy[:, 0]), np.interp(p, s, xy[:, 1])])

    back, ahead, here = at(sv - KINK_CHORD_M), at(sv + KINK_CHORD_M), xy[inner]
    h_in = np.arctan2(*(here - back).T[::-1])
    h_out = np.arctan2(*(ahead - here).T[::-1])
    theta = np.abs(np.arctan2(np.sin(h_out - h_in), np.cos(h_out - h_in)))
    v = np.array([speed_at(p) for p in sv])
    cut = v**2 * theta**2 / (8 * limit_mps2)
    out, last = [], -math.inf
    for idx in np.argsort(-cut):
        if cut[idx] <= MAX_KINK_CUT_M or len(out) >= 3:
            break
        if abs(sv[idx] - last) < 2.0:
            continue
        last = sv[idx]
        lane = route.lane_at(float(sv[idx]))
        out.append(f"heading kink of {math.degrees(theta[idx]):.1f} deg at {sv[idx]:.1f} m "
                   f"({lane.lane_id}) at {v[idx]:.1f} m/s: a car cuts it by {cut[idx]:.2f} m "
                   f"(> {MAX_KINK_CUT_M:g}); smooth the lane there (more shape points on a "
                   "curve" + (", or `arcloc shape` for the junction lane" if lane.junction else "")
                   + ")")
    return out
