"""Georeferenced trace columns: every position of a run (truth, GNSS fixes, every estimate) as
WGS84 latitude/longitude and in the scenario's net frame.

A run's ``x``/``y`` columns are in the localizer's local east/north frame, a tangent plane at
the last fix before the outage: that fix is noisy, so the frame moves from seed to seed (truth
at t = 0 differs by the GNSS error). The net frame (``*_net_x``/``*_net_y``, the SUMO net's own
projected metres, x = y = 0 at its projection origin) is fixed per scenario: traces of several
seeds, profiles or localizers overlay there, and it is the frame of SUMO's own outputs (FCD).
Metrics are computed in the local frame; they are the same in any frame to the projection's
scale (1 ± 1e-6 near the net's origin).
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np

from sim.scenario.lane_map import net_to_lonlat

if TYPE_CHECKING:
    from collections.abc import Callable

    from sim.loop.closed_loop import RunResult


@lru_cache(maxsize=16)
def lonlat_to_net(proj_parameter: str) -> Callable[[Any, Any], tuple[Any, Any]]:
    """WGS84 lon/lat [deg] -> net (projected) metres; the inverse of :func:`net_to_lonlat`."""
    import pyproj

    return pyproj.Transformer.from_crs("EPSG:4326", pyproj.CRS.from_proj4(proj_parameter),
                                       always_xy=True).transform


def estimate_names(result: RunResult) -> list[str]:
    """The estimates of a run by column prefix: ``dr``, ``mm``, then the other localizers."""
    return ["dr", "mm", *result.trace.others]


def local_to_lonlat(result: RunResult, x: np.ndarray, y: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Local-frame positions [m] of ``result`` -> (lon, lat) [deg]; NaN stays NaN."""
    from localizer.tangent_plane import TangentPlane

    return _finite_only(lambda a, b: TangentPlane(result.reference_lat, result.reference_lon
                                                  ).to_geodetic(a, b), x, y)


def lonlat_to_net_xy(proj_parameter: str, lon: np.ndarray, lat: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """(lon, lat) [deg] -> net (x, y) [m]; NaN stays NaN."""
    return _finite_only(lambda a, b: lonlat_to_net(proj_parameter)(a, b), lon, lat)


def _finite_only(convert: Callable[[np.ndarray, np.ndarray], tuple], a: np.ndarray,
                 b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``convert`` applied to the pairs of ``a``, ``b`` that are both finite; NaN elsewhere
    (and no conversion at all when none is)."""
    out_a = np.full(a.shape, np.nan)
    out_b = np.full(a.shape, np.nan)
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.any():
        ca, cb = convert(a[ok], b[ok])
        out_a[ok], out_b[ok] = np.asarray(ca, float), np.asarray(cb, float)
    return out_a, out_b


def georeferenced_columns(result: RunResult, fix_steps: np.ndarray) -> dict[str, np.ndarray]:
    """Per step: ``<e>_lat``, ``<e>_lon`` [deg] and ``<e>_net_x``, ``<e>_net_y`` [m] for the
    truth (rear axle), the GNSS fixes (at ``fix_steps``, the steps of the valid fixes; NaN
    elsewhere) and every estimate (NaN before the outage)."""
    trace, proj = result.trace, result.lane_chain.proj_parameter
    n = len(trace.t)
    lon, lat = net_to_lonlat(proj)(trace.truth_net_x, trace.truth_net_y)
    out = {"truth_lat": np.asarray(lat, float), "truth_lon": np.asarray(lon, float),
           "truth_net_x": np.asarray(trace.truth_net_x, float),
           "truth_net_y": np.asarray(trace.truth_net_y, float)}
    gps_lat, gps_lon = np.full(n, np.nan), np.full(n, np.nan)
    gps_lat[fix_steps] = result.gps["lat"]
    gps_lon[fix_steps] = result.gps["lon"]
    positions = {"gps": (gps_lon, gps_lat)}
    for name in estimate_names(result):
        positions[name] = local_to_lonlat(result, np.asarray(trace[f"{name}_x"], float),
                                          np.asarray(trace[f"{name}_y"], float))
    for name, (lon_e, lat_e) in positions.items():
        net_x, net_y = lonlat_to_net_xy(proj, lon_e, lat_e)
        out.update({f"{name}_lat": lat_e, f"{name}_lon": lon_e, f"{name}_net_x": net_x,
                    f"{name}_net_y": net_y})
    return out
