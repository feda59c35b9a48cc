"""How rough a lane of the map is: the noise of its heading and curvature profiles about their
own smooth course, estimated from the lane's vertices alone.

A surveyed map carries vertex noise; a lane drawn by a few vertices is smooth. The branch
matcher compares the dead reckoning's heading and curvature with the map's, so it must not
read a rough lane's jitter as a misfit (the true branch would be pruned): it widens the
comparison on that lane by this noise. The profiles are sampled every metre: the heading as the
chord over ± ``half_window_m`` (as the matcher reads it), the curvature as the heading change
over :data:`CURVATURE_WINDOW_M`; the curvature's noise is its robust spread (1.4826 × the median
absolute deviation) about its running mean over :data:`SMOOTH_SAMPLES` metres, which arcs,
clothoids and their joins pass; the heading's follows from it (white jitter).
"""

from __future__ import annotations

import math

import numpy as np

CURVATURE_WINDOW_M = 5.0
"""The curvature is the heading change over this length [m] (as the matcher's)."""
SMOOTH_SAMPLES = 15
"""The smooth course is the running mean over this many 1 m samples."""
MAD_TO_STD = 1.4826
"""A normal spread's standard deviation over its median absolute deviation."""


def lane_roughness(xy: np.ndarray, cum: np.ndarray, half_window_m: float
                   ) -> tuple[float, float]:
    """(heading noise [rad], curvature noise [1/m]) of the lane of vertices ``xy`` [m] (shape
    (n, 2), no repeats) at arc lengths ``cum`` [m]; (0, 0) for a lane of at most three vertices
    (one bend: no jitter) or too short to tell."""
    length = float(cum[-1])
    window = int(CURVATURE_WINDOW_M)
    if len(xy) <= 3 or length < SMOOTH_SAMPLES + window:  # a straight line, or a bend
        return 0.0, 0.0
    s = np.arange(0.0, length, 1.0)
    a = np.clip(s - half_window_m, 0.0, length)
    b = np.clip(s + half_window_m, 0.0, length)
    theta = np.unwrap(np.arctan2(np.interp(b, cum, xy[:, 1]) - np.interp(a, cum, xy[:, 1]),
                                 np.interp(b, cum, xy[:, 0]) - np.interp(a, cum, xy[:, 0])))
    curvature = (theta[window:] - theta[:-window]) / CURVATURE_WINDOW_M
    noise = _noise(curvature)
    # the heading's own jitter, white, from the curvature's: two headings over the window
    return noise * CURVATURE_WINDOW_M / math.sqrt(2.0), noise


def _noise(profile: np.ndarray) -> float:
    """The robust spread of ``profile`` about its running mean."""
    smooth = np.convolve(profile, np.full(SMOOTH_SAMPLES, 1.0 / SMOOTH_SAMPLES), mode="valid")
    start = SMOOTH_SAMPLES // 2
    residual = profile[start:start + len(smooth)] - smooth
    return float(MAD_TO_STD * np.median(np.abs(residual - np.median(residual))))
