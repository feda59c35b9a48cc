"""The figure of one run, like the paper's: the map with every estimate and the truth drawn on
top, a second map panel zoomed on the maneuver (from its start to its end position), the X
(east) and Y (north) errors against the time since the outage began in two panels with the
maneuver's time span shaded, the profile's overrides in the title and the legend outside the
axes (never over the road).

Drawn on a :class:`matplotlib.figure.Figure` of its own: pyplot's global state and backend are
never touched, so it works headless and inline in a notebook alike."""

from __future__ import annotations

import textwrap
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from sim.loop.trace import Trace

TRUTH_STYLE = {"color": "black", "lw": 1.6, "ls": (0, (5, 2)), "zorder": 10}
"""The truth: dashed black on top of the estimates, which show through its gaps."""
ESTIMATE_COLORS = ("tab:blue", "tab:orange", "tab:red", "tab:purple", "tab:brown", "tab:pink")
ZOOM_MARGIN_M = 3.0      # [m] around the maneuver's truth in the zoomed panel
ZOOM_HALF_M = (5.0, 10.0)  # [m] its half-width: 10-20 m wide, so that 0.5 m is ~10 pixels
MAP_MARGIN_M = 10.0      # [m] around the outage in the map panel
TITLE_WIDTH = 120        # characters per title line


class RunView(NamedTuple):
    """What the figure draws: plain arrays and strings (cheap to send to a drawing process,
    which then never imports SUMO or pandas)."""

    trace: Trace
    gps: dict[str, np.ndarray]
    map_xy: np.ndarray
    metrics: dict[str, float]
    localizers: tuple[str, ...]
    scenario: str
    paper_id: int | None
    profile: str
    seed: int
    overrides: tuple[tuple[str, Any], ...]
    maneuver_m: tuple[float, float]   # [m] route positions of its start and end (front bumper)

    @property
    def title(self) -> str:
        head = (f"{self.scenario}" + (f" (paper scenario {self.paper_id})"
                                      if self.paper_id else "")
                + f" - profile {self.profile}, seed {self.seed}")
        if self.overrides:
            head += " - --set " + ", ".join(f"{k}={v}" for k, v in self.overrides)
        return "\n".join(textwrap.wrap(head, TITLE_WIDTH, break_on_hyphens=False))


class Estimate(NamedTuple):
    label: str
    x: np.ndarray      # [m] east, the outage's steps
    y: np.ndarray      # [m] north
    color: str


def estimates(view: RunView) -> list[Estimate]:
    """Dead reckoning, the paper's map matching, then every other localizer run, with their
    RMSE X/Y in the label; positions over the outage."""
    tr, m, out = view.trace, view.metrics, view.trace.outage
    series = [("dr", "dead reckoning", tr.dr_x, tr.dr_y),
              ("mm", "map matching (paper)", tr.mm_x, tr.mm_y)]
    series += [(n, n, tr[f"{n}_x"], tr[f"{n}_y"]) for n in view.localizers[1:]]
    return [Estimate(f"{label} (RMSE x {m.get(f'{p}_rmse_x', np.nan):.2f}, "
                     f"y {m.get(f'{p}_rmse_y', np.nan):.2f} m)", x[out], y[out],
                     ESTIMATE_COLORS[i % len(ESTIMATE_COLORS)])
            for i, (p, label, x, y) in enumerate(series)]


def maneuver_steps(trace: Trace, maneuver_m: tuple[float, float]) -> np.ndarray:
    """Indices of the steps whose route position lies in the maneuver [start, end] [m]."""
    start, end = maneuver_m
    return np.flatnonzero((trace.route_pos >= start) & (trace.route_pos <= end))


def _square_limits(ax: Axes, xs: np.ndarray, ys: np.ndarray, margin: float,
                   half_range: tuple[float, float] = (0.0, np.inf),
                   centre: tuple[float, float] | None = None) -> tuple[float, float, float, float]:
    """Equal-aspect square limits around the points (or ``centre``), the half-width within
    ``half_range`` [m]; returns (x0, x1, y0, y1)."""
    xs, ys = xs[np.isfinite(xs)], ys[np.isfinite(ys)]
    cx, cy = centre or ((xs.min() + xs.max()) / 2, (ys.min() + ys.max()) / 2)
    half = float(np.clip(max(np.ptp(xs) / 2, np.ptp(ys) / 2) + margin, *half_range))
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
    ax.set_aspect("equal", adjustable="box")
    return cx - half, cx + half, cy - half, cy + half


def _draw_map(ax: Axes, view: RunView, series: list[Estimate], steps: np.ndarray) -> None:
    tr = view.trace
    ax.plot(view.map_xy[:, 0], view.map_xy[:, 1], color="0.8", lw=6, solid_capstyle="round",
            zorder=1, label="lane map (centerline)")
    ax.plot(view.gps["x"], view.gps["y"], ".", color="tab:green", ms=3, zorder=2,
            label="GPS fixes")
    for i, est in enumerate(series):  # the paper's estimates over the other localizers'
        ax.plot(est.x, est.y, "-", color=est.color, lw=1.2, zorder=4 - i / len(series),
                label=est.label)
    ax.plot(tr.truth_x, tr.truth_y, label="truth (rear axle)", **TRUTH_STYLE)
    ax.plot([0], [0], "r*", ms=10, zorder=11, label="last fix (origin)")
    if steps.size:
        ax.plot(tr.truth_x[steps[[0, -1]]], tr.truth_y[steps[[0, -1]]], "|", color="black",
                ms=14, mew=2, zorder=11, label="maneuver start / end")
    ax.set_xlabel("east x [m]")
    ax.set_ylabel("north y [m]")
    ax.grid(alpha=0.3)


def _draw_errors(ax_x: Axes, ax_y: Axes, view: RunView, series: list[Estimate],
                 steps: np.ndarray) -> None:
    tr = view.trace
    out = tr.outage
    t_est = tr.est_t[out]
    t0 = tr.t[np.argmax(out)] if out.any() else 0.0
    truth_x = np.interp(t_est, tr.t, tr.truth_x)
    truth_y = np.interp(t_est, tr.t, tr.truth_y)
    for ax, axis, truth in ((ax_x, "X (east)", truth_x), (ax_y, "Y (north)", truth_y)):
        for est in series:
            ax.plot(t_est - t0, (est.x if ax is ax_x else est.y) - truth, color=est.color,
                    lw=1.2)
        ax.axhline(0.0, color="black", lw=0.8)
        if steps.size:
            ax.axvspan(tr.t[steps[0]] - t0, tr.t[steps[-1]] - t0, color="0.6", alpha=0.25,
                       lw=0, gid="maneuver", label="maneuver")
        ax.set_ylabel(f"{axis} error [m]")
        ax.grid(alpha=0.3)
    ax_x.set_title("error during the GPS outage (estimate - truth)", fontsize=10)
    ax_x.tick_params(labelbottom=False)
    ax_y.set_xlabel("time since the outage began [s]")


def _frame_outage(ax: Axes, view: RunView, series: list[Estimate]) -> None:
    tr, out = view.trace, view.trace.outage
    _square_limits(ax, np.concatenate([[0.0], tr.truth_x[out], *(e.x for e in series)]),
                   np.concatenate([[0.0], tr.truth_y[out], *(e.y for e in series)]),
                   MAP_MARGIN_M)


def draw_map_panel(view: RunView, ax: Axes) -> None:
    """Only the map over the outage, into a caller's ``ax`` (a notebook's), its legend outside
    the axes on the right."""
    series = estimates(view)
    _draw_map(ax, view, series, maneuver_steps(view.trace, view.maneuver_m))
    _frame_outage(ax, view, series)
    ax.set_title(view.title, fontsize=9)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, frameon=False)


def draw_run(view: RunView, fig: Figure | None = None) -> Figure:
    """The run's figure (four axes: map, zoomed maneuver, X error, Y error) on ``fig`` (a new
    :class:`~matplotlib.figure.Figure` if None)."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    fig = fig if fig is not None else Figure(figsize=(17, 7.2))
    grid = fig.add_gridspec(2, 3, width_ratios=[1.0, 1.0, 1.15], left=0.05, right=0.98,
                            bottom=0.2, top=0.86, wspace=0.22, hspace=0.08)
    ax_map, ax_zoom = fig.add_subplot(grid[:, 0]), fig.add_subplot(grid[:, 1])
    ax_x = fig.add_subplot(grid[0, 2])
    ax_y = fig.add_subplot(grid[1, 2], sharex=ax_x)
    series = estimates(view)
    steps = maneuver_steps(view.trace, view.maneuver_m)
    tr, out = view.trace, view.trace.outage
    for ax in (ax_map, ax_zoom):
        _draw_map(ax, view, series, steps)
    ax_map.set_title("the outage", fontsize=10)
    _frame_outage(ax_map, view, series)
    # centred on the truth half way through the maneuver; a long one is shown in part, at a
    # scale where decimetres remain visible
    zoom = steps if steps.size else np.flatnonzero(out) if out.any() else np.arange(out.size)
    mid = zoom[zoom.size // 2]
    x0, x1, y0, y1 = _square_limits(ax_zoom, tr.truth_x[zoom], tr.truth_y[zoom], ZOOM_MARGIN_M,
                                    ZOOM_HALF_M, (tr.truth_x[mid], tr.truth_y[mid]))
    ax_zoom.set_title(f"zoom on the maneuver ({x1 - x0:.0f} m wide)", fontsize=10)
    ax_map.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="0.3", lw=0.8,
                               ls=":", zorder=12, gid="zoom"))
    _draw_errors(ax_x, ax_y, view, series, steps)
    handles, labels = ax_map.get_legend_handles_labels()
    span = [h for h in ax_x.patches if h.get_gid() == "maneuver"]
    fig.legend(handles + span[:1], labels + ["maneuver (time span)"] * len(span[:1]),
               loc="lower center", ncol=4, fontsize=8.5, frameon=False,
               bbox_to_anchor=(0.5, 0.0))
    fig.suptitle(view.title, fontsize=11)
    return fig
