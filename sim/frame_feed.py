"""Hands one block of CAN frames and GPS receiver outputs to the localizers in arrival order,
and reads back, per step, each localizer's estimate as it stands after that step.

Arrival order is the order a logger would see: the CAN frames received at a step, then the GPS
output of that step; each localizer takes the block in one call
(:meth:`~localizer.ArcLengthLocalizer.feed_block`). Before the outage a localizer has no
estimate, and its rows are NaN.
"""

from __future__ import annotations

import numpy as np

from localizer import PHASE_OUTAGE

ESTIMATE_FIELDS = ("t", "dr_x", "dr_y", "mm_x", "mm_y", "end_of_map")


class LocalizerFeed:
    """Feeds ``localizers`` (the same frames, in the same order, to each). Before the outage a
    localizer has no estimate: its per-step rows are NaN until then."""

    def __init__(self, localizers: list) -> None:
        self.localizers = localizers
        # per localizer: its estimate after the last step fed (the carry into the next block)
        self._last = [np.full((1, len(ESTIMATE_FIELDS)), np.nan) for _ in localizers]

    def block(self, steps: np.ndarray, delivered: np.ndarray, t: np.ndarray, code: np.ndarray,
              value: np.ndarray, gps_steps: np.ndarray, gps_t: np.ndarray, gps_lat: np.ndarray,
              gps_lon: np.ndarray, gps_valid: np.ndarray) -> list[np.ndarray]:
        """Feed the frames (step delivered, timestamp [s], signal code, value in CAN units) and
        the GPS outputs (step, time [s], lat, lon [deg], valid) of the block's ``steps``; return
        per localizer an array (len(steps), 6) of :data:`ESTIMATE_FIELDS` after each step."""
        # a step's GPS output arrives after the step's frames
        gps_at = delivered.searchsorted(gps_steps, side="right")
        out = []
        for i, loc in enumerate(self.localizers):
            in_outage = loc.phase == PHASE_OUTAGE
            frame_est, gps_est = loc.feed_block(t, code, value, gps_at, gps_t, gps_lat, gps_lon,
                                                gps_valid)
            if loc.phase != PHASE_OUTAGE:  # still no estimate
                out.append(np.broadcast_to(self._last[i], (len(steps), len(ESTIMATE_FIELDS))))
                continue
            at, rows = delivered, np.column_stack(frame_est)
            if not in_outage:  # the outage began in this block: GPS outputs matter, in order
                at = np.insert(at, gps_at, gps_steps)
                rows = np.insert(rows, gps_at, np.column_stack(gps_est), axis=0)
                rows[np.isnan(rows[:, 3]), 0] = np.nan  # no estimate yet, no estimate time
            at = np.concatenate([[steps[0] - 1], at])
            rows = np.concatenate([self._last[i], rows])
            per_step = rows[at.searchsorted(steps, side="right") - 1]
            self._last[i] = per_step[-1:]
            out.append(per_step)
        return out
