"""The one part a localizer brings: its estimator, which turns the dead reckoning of the outage
into the matched estimate. Everything else — the GNSS phase, outage detection and
initialization, the dead reckoning, the batches, the frame blocks — is shared
(:class:`localizer.online_localizer.OnlineLocalizer`).

Two kinds, told apart by the class attribute ``batched``:

* :class:`BatchEstimator` (the paper's scheme): a batch is ``batch_size`` frames of the clock
  signal; at the end of each batch the estimator places the matched point from the DR state. In
  between, the estimate is the DR re-initialized at the matched point (or, with
  ``between_batches="along_map"``, the point advanced along the lane by the DR distance since).
* :class:`FrameEstimator`: the matched point after every frame that moves the DR state.

Both are built from the configuration alone, get the :class:`OutageStart` when the outage begins,
and expose ``end_of_map``. Attributes an estimator adds read through the localizer (e.g. a
``matcher``).
"""

from __future__ import annotations

from typing import ClassVar, NamedTuple, Protocol

import numpy as np

from localizer.config import LocalizerConfig
from localizer.outage_start import OutageStart


class BatchEnds(NamedTuple):
    """The dead reckoner's state at consecutive batch ends, oldest first (SI units)."""

    distance_m: list[float]
    """Distance travelled since the outage start [m]."""
    x: list[float]
    """East [m]."""
    y: list[float]
    """North [m]."""
    psi: list[float]
    """Heading [rad], unwrapped."""
    t: list[float]
    """Time [s]."""
    speed_mps: list[float]
    """Speed held [m/s]."""
    road_wheel_angle_rad: list[float]
    """Road-wheel angle held [rad] (the hand-wheel angle over the steering ratio)."""


class _Estimator(Protocol):
    """What both kinds have."""

    batched: ClassVar[bool]
    """True for a :class:`BatchEstimator`, False for a :class:`FrameEstimator`."""
    uses_odometer: bool
    """Whether :attr:`OutageStart.odometer` should carry the odometer readings of the fixes."""
    end_of_map: bool
    """The matched point reached the map's last vertex (it then stays there)."""

    def __init__(self, config: LocalizerConfig) -> None: ...

    def start(self, outage: OutageStart) -> tuple[float, float]:
        """Begin at the outage start; the first matched point (x, y) [m]."""


class BatchEstimator(_Estimator, Protocol):
    """Places the matched point at batch ends."""

    def place(
        self, start_m: float, ends: BatchEnds
    ) -> tuple[list[float | None], list[float | None], list[bool]]:
        """The matched points (x, y) [m] at the ``ends`` of consecutive batches, the first of
        which began at DR distance ``start_m`` [m], and ``end_of_map`` after each. A point of
        None keeps the estimate dead reckoning from where it was (past the map's end)."""

    def lookahead(self, s_m: float) -> tuple[float, float]:
        """The last matched point advanced along the lane by ``s_m`` [m] (not moving it)."""


class FrameEstimator(_Estimator, Protocol):
    """Follows the dead reckoning frame by frame."""

    def follow(self, x: float, y: float) -> tuple[float, float]:
        """The matched point [m] once the DR has moved to (``x``, ``y``) [m]."""

    def follow_many(
        self, x: np.ndarray, y: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`follow` for each DR position in turn: the matched points x, y [m] and
        ``end_of_map`` after each (same arithmetic, hence the same numbers)."""


Estimator = BatchEstimator | FrameEstimator
