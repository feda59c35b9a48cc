"""The GPS outage every localizer shares (paper II-A.2/3): dead reckoning from the last valid fix,
and the estimator's matched point (:mod:`localizer.estimator`).

The dead reckoning starts at (0, 0, ψ0) at the time of the last valid fix, with the CAN values
held there, and replays the frames received since, so it covers the detection delay.

With a batch estimator a batch is ``batch_size`` frames of the clock signal. Inside a batch the
matched estimate is the batch's start point p_i plus the DR displacement since the batch began
(the DR re-initialized at p_i, same heading), or with ``between_batches="along_map"`` p_i advanced
along the lane by the DR distance since; at the batch's last frame the estimator places p_{i+1}
and the estimate becomes it. Where the estimator keeps no point (past the map's end) the offset
stays: the estimate continues as DR from where it was, and ``end_of_map`` is True. A frame
estimator gives the matched point after every frame that moves the DR state.

Blocks of frames (:meth:`OutagePhase.feed_frames`) give exactly what feeding them one by one
gives: the dead reckoning of the block is integrated at once (:mod:`localizer.frame_block`), a
batch estimator runs at the block's batch ends only, a frame estimator on all the block's moves
at once. Frames go one by one where the two could differ: the along-map estimate, unknown codes,
an infinite time, a non-finite state, or the outputs out of step with the dead reckoner (after an
exception in the middle of a frame).
"""

from __future__ import annotations

import math

import numpy as np

from localizer.config import LocalizerConfig
from localizer.dead_reckoning import DeadReckoner
from localizer.estimate import FrameEstimates
from localizer.estimator import BatchEnds, Estimator
from localizer.frame_arrays import (
    GpsOutputs,
    concat_estimates,
    feed_one_by_one,
    new_tuple,
    no_estimates,
)
from localizer.frame_block import AcceptedBlock, accept_block, apply_block, codes_are_valid
from localizer.outage_start import OutageStart
from localizer.signals import SIGNAL_CODES
from localizer.zero_velocity import ZuptDeadReckoner

_INF = math.inf


class OutagePhase:
    """Dead reckoning and the matched estimate from the outage start on.

    :param start: the outage start. :param estimator: the localizer's estimator (not yet
        started). :param config: the localizer's parameters.

    Attributes, plain: ``t`` [s], ``dr_x``, ``dr_y``, ``mm_x``, ``mm_y`` [m], ``end_of_map``,
    ``batch_count``, ``dead_reckoner``, ``estimator``; the batch bookkeeping ``samples``
    (clock frames in the current batch), ``batch_d0`` (DR distance when it began [m]),
    ``offset_x``, ``offset_y`` (the matched point minus the DR position then [m]) and
    ``along_map`` (the along-map estimate is in use); ``fixes_after_outage_count`` (valid GPS
    fixes received, ignored).
    """

    def __init__(self, start: OutageStart, estimator: Estimator, config: LocalizerConfig) -> None:
        pose = dict(
            wheelbase_m=config.wheelbase_m,
            steering_ratio=config.steering_ratio,
            heading_source=config.heading_source,
            x=0.0,
            y=0.0,
            psi=start.heading_rad,
            t0=start.t,
        )
        # An estimator that asks for the zero-velocity update gets a dead reckoner with it.
        zupt = getattr(estimator, "zero_velocity_update", False)
        dr = (ZuptDeadReckoner(settle_s=config.zupt_settle_s,
                               min_standstill_s=config.zupt_min_standstill_s, **pose)
              if zupt else DeadReckoner(**pose))
        self._zupt = zupt
        for name, value in start.held:
            dr.feed(start.t, name, value)
        x1, y1 = estimator.start(start)
        self.dead_reckoner = dr
        self.estimator = estimator
        self._batched = estimator.batched
        self._batch_size = config.batch_size
        # A frame estimator has no batches: no signal closes one.
        self._clock_signal = config.batch_clock_signal if self._batched else None
        self._clock_code = SIGNAL_CODES[config.batch_clock_signal]
        self.along_map = self._batched and config.between_batches == "along_map"
        # The estimate after a frame that moves the DR to (x, y) [m], other than DR + offset:
        # the frame estimator's, or the along-map estimate between batch ends.
        if not self._batched:
            self._follow = estimator.follow
        else:
            self._follow = self._along_map if self.along_map else None
        self.t = start.t
        self.dr_x = 0.0
        self.dr_y = 0.0
        self.mm_x = self.offset_x = x1
        self.mm_y = self.offset_y = y1
        self.end_of_map = False
        self.batch_count = 0
        self.batch_d0 = 0.0
        self.samples = 0
        self.fixes_after_outage_count = 0
        # DR heading [rad] after each frame fed, arrays or single values in order, when kept
        # (:meth:`OnlineLocalizer.keep_headings`); None: not kept
        self.heading_log: list[np.ndarray | float] | None = None

    def replay(self, frames: tuple[tuple[float, str, float], ...]) -> None:
        """Feed the frames received between the last fix and the detection, (t [s], signal,
        value in CAN units) each (:attr:`OutageStart.replay`)."""
        if len(frames) > 1:
            t, names, values = zip(*frames, strict=True)
            codes = np.array([SIGNAL_CODES[name] for name in names], dtype=np.int8)
            self.feed_frames(np.array(t), codes, np.array(values), False)
        else:
            for frame in frames:
                self.feed_can(*frame)

    def row(self) -> tuple:
        """(t, dr_x, dr_y, mm_x, mm_y, end_of_map) as they stand."""
        return (self.t, self.dr_x, self.dr_y, self.mm_x, self.mm_y, self.end_of_map)

    # ------------------------------------------------------------------ one frame

    def feed_can(self, t: float, signal: str, value: float) -> None:
        """One CAN frame: time [s], signal name, value in CAN units."""
        try:
            self._feed_can(t, signal, value)
        finally:
            if self.heading_log is not None:
                self.heading_log.append(self.dead_reckoner.psi)

    def _feed_can(self, t: float, signal: str, value: float) -> None:
        dr = self.dead_reckoner
        t_before = self.t
        if not dr.feed(t, signal, value):
            return
        if signal == self._clock_signal:
            self.samples += 1
            if self.samples >= self._batch_size:
                self._close_batch()
                return
        if t != t_before:  # accepted and newer: the state moved, refresh the outputs
            self.t = t
            x = self.dr_x = dr.x
            y = self.dr_y = dr.y
            follow = self._follow
            if follow is None:
                self.mm_x = x + self.offset_x
                self.mm_y = y + self.offset_y
            else:
                self.mm_x, self.mm_y = follow(x, y)
                self.end_of_map = self.estimator.end_of_map

    def _along_map(self, _x: float, _y: float) -> tuple[float, float]:
        """The between-batches estimate ``along_map``: the batch's start point advanced along
        the lane by the DR distance since."""
        return self.estimator.lookahead(self.dead_reckoner.distance_m - self.batch_d0)

    def _close_batch(self) -> None:
        """End of batch i: the estimator places p_{i+1}, batch i + 1 starts from there."""
        dr = self.dead_reckoner
        x = dr.x
        y = dr.y
        ends = BatchEnds([dr.distance_m], [x], [y], [dr.psi], [dr.t], [dr.speed_mps],
                         [dr.road_wheel_angle_rad])
        (px,), (py,), _past = self.estimator.place(self.batch_d0, ends)
        if px is not None:  # re-initialize the DR at p_{i+1}
            self.offset_x = px - x
            self.offset_y = py - y
        self.batch_d0 = dr.distance_m
        self.samples = 0
        self.batch_count += 1
        if self.estimator.end_of_map:
            self.end_of_map = True
            self.along_map = False
            self._follow = None
        self.t = dr.t
        self.dr_x = x
        self.dr_y = y
        self.mm_x = x + self.offset_x
        self.mm_y = y + self.offset_y

    # ------------------------------------------------------------------ blocks of frames

    def feed_frames(
        self, t: np.ndarray, code: np.ndarray, value: np.ndarray, outputs: bool
    ) -> FrameEstimates | None:
        """Frames in arrival order (at least one; times [s], signal codes, values in CAN
        units), as :meth:`feed_can` one by one; ``outputs``: return the estimates after each."""
        dr = self.dead_reckoner
        if (
            self.along_map
            or not codes_are_valid(code)
            or (self._zupt and dr.engaged(code, value))
            or not (self.t == dr.t and self.dr_x == dr.x and self.dr_y == dr.y)
        ):
            return feed_one_by_one(self.feed_can, self.row, t, code, value, outputs)
        # inf - inf or an overflow only arise where the block goes one by one after all.
        with np.errstate(all="ignore"):
            accepted = accept_block(dr, t, code, value)
            if accepted is None:
                return feed_one_by_one(self.feed_can, self.row, t, code, value, outputs)
            if accepted.block is None:  # nothing accepted: nothing moves
                dr.out_of_order_count += accepted.out_of_order
                dr.invalid_count += accepted.invalid
                if self.heading_log is not None:
                    self.heading_log.append(np.full(len(t), dr.psi))
                return _unchanged(self.row(), len(t)) if outputs else None
            t_before = dr.t
            apply_block(dr, accepted.block, accepted.out_of_order, accepted.invalid)
            if self.heading_log is not None:
                self.heading_log.append(_per_frame(accepted, accepted.block.psi))
            self.t = dr.t
            self.dr_x = dr.x
            self.dr_y = dr.y
            if self._batched:
                states = self._batch_states(accepted)
            else:
                states = self._follow_states(accepted, t_before)
        return _frame_outputs(t, accepted, states) if outputs else None

    def feed_block(
        self, t: np.ndarray, code: np.ndarray, value: np.ndarray, gps: GpsOutputs
    ) -> tuple[FrameEstimates, FrameEstimates] | None:
        """Frames and GPS receiver outputs in arrival order (see ``feed_block`` of the
        localizers): an output only counts if valid, so the frames go in one pass, cut only at
        valid outputs (whose count must be right if a frame raises); the outputs' estimates are
        those after the frames before them. None, with nothing fed, for unknown codes among
        valid outputs (the caller feeds in arrival order)."""
        n = len(t)
        at = gps.at
        before = self.row()  # for outputs before the block's first frame
        if True in gps.valid:
            if not codes_are_valid(code):
                return None
            parts: list[FrameEstimates] = []
            start = 0
            for g, fix_valid in zip(at, gps.valid, strict=True):
                if fix_valid:
                    if g > start:
                        parts.append(self.feed_frames(t[start:g], code[start:g], value[start:g],
                                                      True))
                        start = g
                    self.fixes_after_outage_count += 1
            if start < n:
                parts.append(self.feed_frames(t[start:], code[start:], value[start:], True))
            frames = concat_estimates(parts) if parts else no_estimates()
        else:
            frames = self.feed_frames(t, code, value, True) if n else no_estimates()
        if not at:
            return frames, no_estimates()
        if at[0]:  # every output comes after a frame
            index = np.array(at, dtype=np.intp)
            index -= 1
            return frames, new_tuple(FrameEstimates, tuple(column[index] for column in frames))
        columns = []
        for column, first in zip(frames, before, strict=True):
            ext = np.empty(n + 1, dtype=column.dtype)
            ext[0] = first
            ext[1:] = column
            columns.append(ext[at])
        return frames, new_tuple(FrameEstimates, tuple(columns))

    def _batch_states(self, accepted: AcceptedBlock) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Batch ends of a block: every ``batch_size``-th accepted clock-signal frame, counting
        on from the samples of the current batch; the estimator places their points. The
        matched estimate and ``end_of_map`` at each state of the block (entry 0 before it)."""
        block = accepted.block
        size = self._batch_size
        clock = np.flatnonzero(accepted.code == self._clock_code)
        samples = self.samples
        ends = clock[size - samples - 1 :: size]
        self.samples = (samples + len(clock)) % size
        offset_x = self.offset_x
        offset_y = self.offset_y
        end_of_map = self.end_of_map
        if len(ends):
            after = ends + 1  # entry k of the block arrays: after the k-th accepted frame
            xs = block.x[after].tolist()
            ys = block.y[after].tolist()
            distances = block.distance_m[after].tolist()
            batch_ends = BatchEnds(distances, xs, ys, block.psi[after].tolist(),
                                   accepted.t[ends].tolist(), block.speeds_mps[after].tolist(),
                                   block.road_wheel_angles_rad[after].tolist())
            pxs, pys, past = self.estimator.place(self.batch_d0, batch_ends)
            offsets_x = [offset_x]
            offsets_y = [offset_y]
            past_end = [end_of_map]
            for px, py, x, y, past_now in zip(pxs, pys, xs, ys, past, strict=True):
                if px is not None:
                    offset_x = px - x
                    offset_y = py - y
                end_of_map = end_of_map or past_now
                offsets_x.append(offset_x)
                offsets_y.append(offset_y)
                past_end.append(end_of_map)
            self.batch_d0 = distances[-1]
            self.offset_x = offset_x
            self.offset_y = offset_y
            self.batch_count += len(ends)
            self.end_of_map = end_of_map
            batch = np.zeros(len(block.x), dtype=np.intp)
            batch[after] = 1
            np.add.accumulate(batch, out=batch)
            mm_x = block.x + np.array(offsets_x)[batch]
            mm_y = block.y + np.array(offsets_y)[batch]
            past_states = np.array(past_end)[batch]
        else:
            mm_x = block.x + offset_x
            mm_y = block.y + offset_y
            past_states = np.full(len(block.x), end_of_map)
        self.mm_x = self.dr_x + offset_x
        self.mm_y = self.dr_y + offset_y
        return mm_x, mm_y, past_states

    def _follow_states(
        self, accepted: AcceptedBlock, t_before: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The frame estimator on the block's moves (accepted frames newer than the state
        before them): the matched estimate and ``end_of_map`` at each state of the block (entry
        0 before it)."""
        block = accepted.block
        t = accepted.t
        moved = np.empty(len(t), dtype=bool)
        moved[0] = t[0] > t_before
        np.greater(t[1:], t[:-1], out=moved[1:])
        mx, my, past = self.estimator.follow_many(block.x[1:][moved], block.y[1:][moved])
        last = np.empty(len(t) + 1, dtype=np.intp)  # per state: moves so far
        last[0] = 0
        np.add.accumulate(moved, out=last[1:])
        columns = []
        for before, column in ((self.mm_x, mx), (self.mm_y, my), (self.end_of_map, past)):
            ext = np.empty(len(column) + 1, dtype=column.dtype)
            ext[0] = before
            ext[1:] = column
            columns.append(ext[last])
        mm_x, mm_y, past_states = columns
        self.mm_x = float(mm_x[-1])
        self.mm_y = float(mm_y[-1])
        self.end_of_map = bool(past_states[-1])
        return mm_x, mm_y, past_states


def _per_frame(accepted: AcceptedBlock, states: np.ndarray) -> np.ndarray:
    """A DR quantity after each frame of a block from its value at each state (entry 0 before
    the block): a frame that is not accepted leaves it as it was."""
    if accepted.mask is None:
        return states[1:]
    return states[np.add.accumulate(accepted.mask, dtype=np.intp)]


def _unchanged(row: tuple, n: int) -> FrameEstimates:
    """The estimates after n frames that change nothing: ``row`` repeated."""
    return FrameEstimates(*(np.full(n, value) for value in row))


def _frame_outputs(
    t: np.ndarray, accepted: AcceptedBlock, states: tuple[np.ndarray, np.ndarray, np.ndarray]
) -> FrameEstimates:
    """The estimates after each frame of a block (times ``t`` [s]) from those at each state: a
    frame that does not move the state leaves them as they were."""
    block = accepted.block
    mm_x, mm_y, past = states
    if accepted.mask is None:
        return new_tuple(
            FrameEstimates, (t.copy(), block.x[1:], block.y[1:], mm_x[1:], mm_y[1:], past[1:])
        )
    state = np.add.accumulate(accepted.mask, dtype=np.intp)
    return new_tuple(
        FrameEstimates,
        (accepted.t_after, block.x[state], block.y[state], mm_x[state], mm_y[state], past[state]),
    )
