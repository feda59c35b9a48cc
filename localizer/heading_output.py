"""The heading estimate of a localizer in the outage, for a driver that steers on it: the
dead-reckoning heading after every CAN frame (kept on request) and the heading error the
estimator found (:class:`HeadingOutput`, a part of :class:`localizer.OnlineLocalizer`)."""

from __future__ import annotations

import numpy as np


class HeadingOutput:
    """Needs ``outage_phase`` (None before the outage), ``estimator`` and ``_keep_headings``
    (False until :meth:`keep_headings`) of the localizer it is part of."""

    outage_phase: object | None
    estimator: object
    _keep_headings: bool

    def keep_headings(self) -> None:
        """From the outage on, keep the heading estimate after every CAN frame fed (for
        :meth:`take_headings`): the localizer's dead-reckoning heading ψ [rad] (unwrapped, CCW
        from east; with the zero-velocity update where the estimator uses it)."""
        self._keep_headings = True
        if self.outage_phase is not None and self.outage_phase.heading_log is None:
            self.outage_phase.heading_log = []

    def heading_offset_at(self, t: np.ndarray) -> np.ndarray:
        """The error of the dead-reckoning heading at times ``t`` [s] as the estimator found it
        (e.g. the heading-profile matcher's turn fixes) [rad]; zeros for an estimator that
        estimates none. The heading estimate is the DR heading minus this."""
        of = getattr(self.estimator, "heading_offset_at", None)
        return of(t) if of is not None else np.zeros(np.shape(t))

    def take_headings(self) -> np.ndarray:
        """The headings [rad] kept since the last call, one per CAN frame that reached the
        outage phase, in arrival order (the last ones of the frames fed: those before the
        outage have none); empty if none."""
        log = self.outage_phase.heading_log if self.outage_phase is not None else None
        if not log:
            return np.empty(0)
        out = np.concatenate([np.atleast_1d(np.asarray(h, float)) for h in log])
        log.clear()
        return out
