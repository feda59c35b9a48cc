"""``check``'s projection rule: the net's x/y must be a transverse Mercator centred near the net
(scale 1), so that grid north is true north across the net and a metre is a metre. UTM, another
projection, or a transverse Mercator centred on another place would rotate and scale the lanes
against the GNSS fixes (the grid convergence grows with the distance from the central meridian:
about 0.5 deg at 100 km at mid latitudes)."""

from __future__ import annotations

import math

MAX_ORIGIN_DISTANCE_M = 5000.0  # [m] projection centre to the net's bounding box, at most
TRANSVERSE_MERCATOR = ("tmerc", "etmerc")


def proj_parameters(proj: str) -> dict[str, str]:
    """``+key=value`` tokens of a PROJ string (flags map to "")."""
    out = {}
    for token in proj.split():
        if token.startswith("+"):
            key, _, value = token[1:].partition("=")
            out[key] = value
    return out


def projection_problem(proj: str, boundary: tuple[float, float, float, float],
                       to_lonlat) -> str:
    """"" if ``proj`` passes, else what is wrong and the fix. ``boundary`` is the net's
    (xmin, ymin, xmax, ymax) [m]; ``to_lonlat(x, y)`` maps net metres to lon/lat [deg]."""
    xmin, ymin, xmax, ymax = boundary
    lon, lat = to_lonlat((xmin + xmax) / 2, (ymin + ymax) / 2)
    fix = (f"use \"+proj=tmerc +lat_0={lat:.5f} +lon_0={lon:.5f} +k=1 +x_0=0 +y_0=0 "
           "+ellps=WGS84 +datum=WGS84 +units=m +no_defs\" (centred on the net; move the "
           "x/y so the net stays there)")
    params = proj_parameters(proj)
    name = params.get("proj", "")
    if name == "utm":
        return (f"projection {proj!r} is UTM: its central meridian lies far from the net, "
                f"which rotates the lanes against true north; {fix}")
    if name not in TRANSVERSE_MERCATOR:
        return f"projection {proj!r} is not transverse Mercator (+proj=tmerc); {fix}"
    for key in ("k", "k_0"):
        if key in params and not _is_one(params[key]):
            return f"projection scale +{key}={params[key]} scales the net (need 1); {fix}"
    try:
        cx, cy = float(params.get("x_0", 0) or 0), float(params.get("y_0", 0) or 0)
    except ValueError:
        return f"projection {proj!r}: +x_0/+y_0 are not numbers; {fix}"
    dx = max(xmin - cx, 0.0, cx - xmax)
    dy = max(ymin - cy, 0.0, cy - ymax)
    distance = math.hypot(dx, dy)
    if distance > MAX_ORIGIN_DISTANCE_M:
        return (f"projection centre (+lat_0/+lon_0) is {distance / 1000:.1f} km from the net "
                f"(at most {MAX_ORIGIN_DISTANCE_M / 1000:g} km): grid north is not true north "
                f"there; {fix}")
    return ""


def _is_one(text: str) -> bool:
    try:
        return abs(float(text) - 1.0) < 1e-12
    except ValueError:
        return False
