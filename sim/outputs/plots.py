"""Per-scenario figures like the paper's: truth / GPS / DR / matched over the lane map, and the
position error against time during the outage. Off the regression path (matplotlib is slow)."""

from __future__ import annotations

from concurrent.futures import Future, ProcessPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from sim.atomic_files import write_atomic

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from sim.loop.closed_loop import RunResult
    from sim.loop.trace import Trace


class FigureData(NamedTuple):
    """What a figure draws: plain arrays and strings, cheap to send to a drawing process (which
    then never imports SUMO or pandas)."""

    trace: Trace
    gps: dict[str, np.ndarray]
    map_xy: np.ndarray
    metrics: dict[str, float]
    localizers: tuple[str, ...]
    title: str

    @classmethod
    def of(cls, result: RunResult) -> FigureData:
        pid = result.scenario.paper_id
        title = (f"{result.scenario.name}" + (f" (paper scenario {pid})" if pid else "")
                 + f" - profile {result.profile.name}, seed {result.seed}")
        return cls(result.trace, result.gps, result.map_xy, result.metrics, result.localizers,
                   title)


def plot_run(result: RunResult | FigureData, path: Path | None = None,
             ax: Axes | None = None) -> Figure:
    """The figure of ``result``: the map and the error panels in a new Figure, or only the map
    panel drawn into ``ax``; written as a PNG to ``path`` (atomically) if given. Never touches
    pyplot or the matplotlib backend (a notebook's inline plots keep working)."""
    from matplotlib.figure import Figure

    result = result if isinstance(result, FigureData) else FigureData.of(result)
    if ax is not None:
        _draw_map(ax, result)
        fig = ax.figure
    else:
        fig = Figure(figsize=(13, 5.5))
        ax_map, ax_err = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.2, 1]})
        _draw_map(ax_map, result)
        _draw_errors(ax_err, result)
        fig.suptitle(result.title)
        # fixed margins: tight_layout would draw the figure once more just to measure it
        fig.subplots_adjust(left=0.06, right=0.98, bottom=0.1, top=0.9, wspace=0.18)
    if path is not None:
        write_atomic(path, lambda p: fig.savefig(p, dpi=110, format="png"))
    return fig


COLORS = ("tab:red", "tab:purple", "tab:brown", "tab:pink")  # the other localizers'


def _draw_map(ax_map: Axes, result: FigureData) -> None:
    """Truth, GPS fixes and the estimates over the lane map, framed on the outage."""
    tr, gps, m = result.trace, result.gps, result.metrics
    out = tr.outage
    ax_map.plot(result.map_xy[:, 0], result.map_xy[:, 1], color="0.75", lw=6,
                solid_capstyle="round", label="lane map (centerline)")
    ax_map.plot(tr.truth_x, tr.truth_y, "k-", lw=1.2, label="truth (rear axle)")
    ax_map.plot(gps["x"], gps["y"], ".", color="tab:green", ms=3, label="GPS fixes")
    ax_map.plot(tr.dr_x[out], tr.dr_y[out], "-", color="tab:blue", lw=1.2,
                label=f"dead reckoning (RMSE x {m['dr_rmse_x']:.2f}, y {m['dr_rmse_y']:.2f} m)")
    ax_map.plot(tr.mm_x[out], tr.mm_y[out], "-", color="tab:orange", lw=1.2,
                label=f"map matching (RMSE x {m['mm_rmse_x']:.2f}, y {m['mm_rmse_y']:.2f} m)")
    for name, color in zip(result.localizers[1:], COLORS, strict=False):
        ax_map.plot(tr[f"{name}_x"][out], tr[f"{name}_y"][out], "-", color=color, lw=1.0,
                    label=f"{name} (RMSE x {m[f'{name}_rmse_x']:.2f}, "
                    f"y {m[f'{name}_rmse_y']:.2f} m)")
    ax_map.plot([0], [0], "r*", ms=10, label="last fix (origin)")
    # Frame the outage: truth, DR and matched during it, plus a margin (and the origin).
    xs = np.concatenate([[0.0], tr.truth_x[out], tr.dr_x[out], tr.mm_x[out]])
    ys = np.concatenate([[0.0], tr.truth_y[out], tr.dr_y[out], tr.mm_y[out]])
    cx, cy = (np.nanmin(xs) + np.nanmax(xs)) / 2, (np.nanmin(ys) + np.nanmax(ys)) / 2
    half = max(np.nanmax(xs) - np.nanmin(xs), np.nanmax(ys) - np.nanmin(ys)) / 2 + 10.0
    ax_map.set_xlim(cx - half, cx + half)
    ax_map.set_ylim(cy - half, cy + half)
    ax_map.set_aspect("equal", adjustable="box")
    ax_map.set_xlabel("east x [m]")
    ax_map.set_ylabel("north y [m]")
    ax_map.legend(loc="best", fontsize=8)
    ax_map.grid(alpha=0.3)


def _draw_errors(ax_err: Axes, result: FigureData) -> None:
    """The position error of every estimate against time during the outage."""
    tr = result.trace
    out = tr.outage
    t = tr.t[out]
    tx, ty = tr.truth_x[out], tr.truth_y[out]
    ax_err.plot(t, np.hypot(tr.dr_x[out] - tx, tr.dr_y[out] - ty), color="tab:blue",
                label="dead reckoning")
    ax_err.plot(t, np.hypot(tr.mm_x[out] - tx, tr.mm_y[out] - ty), color="tab:orange",
                label="map matching (paper)")
    for name, color in zip(result.localizers[1:], COLORS, strict=False):
        ax_err.plot(t, np.hypot(tr[f"{name}_x"][out] - tx, tr[f"{name}_y"][out] - ty),
                    color=color, label=name)
    ax_err.set_xlabel("time [s]")
    ax_err.set_ylabel("position error [m]")
    ax_err.set_title("error during the GPS outage")
    ax_err.legend(loc="upper left", fontsize=8)
    ax_err.grid(alpha=0.3)


def _import_matplotlib() -> None:
    import matplotlib.backends.backend_agg  # noqa: F401  (the slow imports, done while SUMO
    import matplotlib.figure  # noqa: F401                 runs)


class BackgroundPlotter:
    """Draws figures in a separate process while the main one goes on simulating: the
    matplotlib import and the drawing overlap the SUMO runs. When the main process is done
    simulating it draws the figures the helper has not started yet."""

    def __init__(self) -> None:
        import multiprocessing

        from sim.child_processes import die_with_parent

        self._pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"),
                                         initializer=die_with_parent)
        self._warm = self._pool.submit(_import_matplotlib)
        self._jobs: list[tuple[Future, FigureData, Path]] = []

    def submit(self, result: RunResult, path: Path) -> None:
        data = FigureData.of(result)
        self._jobs.append((self._pool.submit(plot_run, data, path), data, path))

    def wait(self) -> None:
        """Draw what the helper has not started (newest first), then wait for the rest;
        re-raises a drawing error."""
        try:
            for job, result, path in reversed(self._jobs):
                if job.cancel():
                    plot_run(result, path)
            self._warm.result()
            for job, _, _ in self._jobs:
                if not job.cancelled():
                    job.result()
        finally:
            self._pool.shutdown()
