"""Hands one block of CAN frames and GPS receiver outputs to the localizers in arrival order,
and reads back, per step, each localizer's estimate as it stands after that step.

Arrival order is the order a logger would see: the CAN frames received at a step, then the GPS
output of that step. While any localizer is still before the outage, the frames go in chunks
between GPS outputs (a fix can change what the next frames mean); once all are in the outage,
a GPS output changes nothing but a counter and the whole block goes in one call. Before the
outage a localizer has no estimate, and its rows are NaN.
"""

from __future__ import annotations

import math

import numpy as np

from localizer import PHASE_OUTAGE

ESTIMATE_FIELDS = ("t", "dr_x", "dr_y", "mm_x", "mm_y", "end_of_map")


class LocalizerFeed:
    """Feeds ``localizers`` (the same frames, in the same order, to each). Before the outage a
    localizer has no estimate: its per-step rows are NaN until then."""

    def __init__(self, localizers: list) -> None:
        self.localizers = localizers
        # per localizer: its estimate after the last step fed (the carry into the next block)
        self._last = [(math.nan,) * len(ESTIMATE_FIELDS) for _ in localizers]

    @staticmethod
    def _snapshot(loc) -> np.ndarray:
        return np.array([(loc.t, loc.dr_x, loc.dr_y, loc.mm_x, loc.mm_y, loc.end_of_map)], float)

    def block(self, steps: np.ndarray, delivered: np.ndarray, t: np.ndarray, code: np.ndarray,
              value: np.ndarray, gps_steps: np.ndarray, gps_t: np.ndarray, gps_lat: np.ndarray,
              gps_lon: np.ndarray, gps_valid: np.ndarray) -> list[np.ndarray]:
        """Feed the frames (step delivered, timestamp [s], signal code, value in CAN units) and
        the GPS outputs (step, time [s], lat, lon [deg], valid) of the block's ``steps``; return
        per localizer an array (len(steps), 6) of :data:`ESTIMATE_FIELDS` after each step."""
        locs = self.localizers
        parts: list[list[tuple[np.ndarray, np.ndarray]]] = [[] for _ in locs]
        gps = list(zip(gps_t.tolist(), gps_lat.tolist(), gps_lon.tolist(), gps_valid.tolist(),
                       strict=True))
        if all(loc.phase == PHASE_OUTAGE for loc in locs):
            for i, loc in enumerate(locs):
                parts[i].append((delivered, np.column_stack(loc.feed_can_frames(t, code, value))))
                for fix in gps:
                    loc.feed_gps(*fix)
        else:
            ends = np.searchsorted(delivered, gps_steps, side="right").tolist()
            ends.append(len(delivered))  # the frames after the block's last GPS output
            start = 0
            for j, end in enumerate(ends):
                for i, loc in enumerate(locs):
                    if end > start:
                        est = loc.feed_can_frames(t[start:end], code[start:end],
                                                  value[start:end])
                        if loc.phase == PHASE_OUTAGE:
                            parts[i].append((delivered[start:end], np.column_stack(est)))
                    if j < len(gps):
                        loc.feed_gps(*gps[j])
                        if loc.phase == PHASE_OUTAGE:
                            parts[i].append((gps_steps[j:j + 1], self._snapshot(loc)))
                start = end
        out = []
        first = int(steps[0])
        for i in range(len(locs)):
            if not parts[i]:
                out.append(np.tile(self._last[i], (len(steps), 1)))
                continue
            at = np.concatenate([[first - 1], *(p[0] for p in parts[i])])
            values = np.vstack([np.array([self._last[i]]), *(p[1] for p in parts[i])])
            per_step = values[np.searchsorted(at, steps, side="right") - 1]
            self._last[i] = tuple(per_step[-1])
            out.append(per_step)
        return out
