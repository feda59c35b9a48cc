"""Zero-velocity update (ZUPT) of the dead reckoning: a car whose wheels stand still does not
turn, so while the wheel speed reads 0 the gyro measures its own bias.

:class:`ZuptDeadReckoner` is the :class:`~localizer.dead_reckoning.DeadReckoner` plus, with the
gyro as heading source:

* stand-still: the held wheel speed is 0 and has been for ``settle_s`` [s] (the car may still
  creep below the wheel sensor's floor, or rock on its springs, just after the wheel speed drops
  to 0). From the first frame after that, the heading is held (ψ̇ = 0) and every yaw-rate frame
  is a sample of the bias;
* when the wheel speed reads non-zero again, the mean of the stand-still's samples becomes the
  bias estimate ``bias_rps`` (if it spans at least ``min_standstill_s`` [s]; a later stop
  replaces it: the bias wanders) and is subtracted from every yaw-rate frame from then on.

Without a stand-still nothing differs from the plain dead reckoner: the bias estimate is 0 and
the arithmetic is the same, operation for operation (:meth:`ZuptDeadReckoner.engaged` says when
the block path of :mod:`localizer.frame_block`, which does not know the ZUPT, still applies).
"""

from __future__ import annotations

import math

import numpy as np

from localizer.dead_reckoning import DeadReckoner
from localizer.signals import SIGNAL_CODES, VEHICLE_SPEED, YAW_RATE

_INF = math.inf
_CODE_SPEED = SIGNAL_CODES[VEHICLE_SPEED]


class ZuptDeadReckoner(DeadReckoner):
    """Dead reckoning with the zero-velocity update (module docstring).

    :param settle_s: wheel speed 0 for this long [s] before the heading is held and the bias
        sampled. :param min_standstill_s: the shortest sampled stand-still [s] whose mean
        becomes the bias estimate. Other parameters: :class:`DeadReckoner`.

    State beyond the dead reckoner's: ``bias_rps`` (the gyro bias subtracted [rad/s]),
    ``standing`` (heading held now), ``standstill_count`` (stand-stills that gave an estimate),
    ``held_heading_s`` (time the heading was held, in total [s]).
    """

    __slots__ = (
        "_rest_since",
        "_sample_count",
        "_sample_first_t",
        "_sample_last_t",
        "_sample_sum",
        "bias_rps",
        "held_heading_s",
        "min_standstill_s",
        "settle_s",
        "standing",
        "standstill_count",
    )

    def __init__(self, *, settle_s: float = 1.0, min_standstill_s: float = 2.0,
                 **dead_reckoner: float | str) -> None:
        super().__init__(**dead_reckoner)
        if not settle_s >= 0.0 or not min_standstill_s >= 0.0:
            raise ValueError("settle_s and min_standstill_s must be >= 0")
        self.settle_s = float(settle_s)
        self.min_standstill_s = float(min_standstill_s)
        self.bias_rps = 0.0
        self.standing = False
        self.standstill_count = 0
        self.held_heading_s = 0.0
        self._rest_since = _INF  # time the wheel speed last became 0 [s]; inf while moving
        self._sample_sum = 0.0
        self._sample_count = 0
        self._sample_first_t = _INF
        self._sample_last_t = _INF

    def engaged(self, code: np.ndarray, value: np.ndarray) -> bool:
        """Whether a block of frames (signal codes, values in CAN units) may meet the ZUPT:
        a bias is subtracted, the wheel speed reads 0 now, or it does in the block. Otherwise
        the plain block path computes exactly what :meth:`feed` does."""
        if self.bias_rps != 0.0 or self.speed_mps == 0.0 or self._rest_since < _INF:
            return True
        return bool(np.any(value[code == _CODE_SPEED] == 0.0))

    def feed(self, t: float, signal: str, value: float) -> bool:
        """:meth:`DeadReckoner.feed` with the heading held while standing and the bias
        estimate subtracted from the gyro."""
        gyro = not self._steering_heading
        if gyro:
            # the rate integrated up to t: held while standing, the gyro minus its bias else
            if not self.standing and self._rest_since < _INF and t > self.t \
                    and self.t - self._rest_since >= self.settle_s:
                self.standing = True
            if self.standing:
                self.heading_rate_rps = 0.0
                if t > self.t:
                    self.held_heading_s += t - self.t
        if not super().feed(t, signal, value):
            return False
        if signal == VEHICLE_SPEED:
            self._speed_frame(t, value)
        if gyro:
            if signal == YAW_RATE and self.standing:
                self._sample_sum += self.yaw_rate_rps
                self._sample_count += 1
                if self._sample_count == 1:
                    self._sample_first_t = t
                self._sample_last_t = t
            # what feed holds: the gyro, less the bias, or nothing while standing
            self.heading_rate_rps = 0.0 if self.standing else self.yaw_rate_rps - self.bias_rps
        return True

    def _speed_frame(self, t: float, value_kph: float) -> None:
        """A wheel-speed frame: a stand-still begins at the first 0, ends at the first non-0."""
        if value_kph == 0.0:
            if self._rest_since == _INF:
                self._rest_since = t
            return
        if self.standing and self._sample_count and \
                self._sample_last_t - self._sample_first_t >= self.min_standstill_s:
            self.bias_rps = self._sample_sum / self._sample_count
            self.standstill_count += 1
        self.standing = False
        self._rest_since = _INF
        self._sample_sum = 0.0
        self._sample_count = 0
        self._sample_first_t = self._sample_last_t = _INF

