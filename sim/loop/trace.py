"""The per-step trace of a run: one typed record, its columns declared once (the fields of
:class:`Trace`), read as ``trace.mm_x`` or ``trace["mm_x"]``. The localizers run beside the
paper's add a column pair each, ``<name>_x`` and ``<name>_y``.

``traces.parquet`` holds the columns in field order, then those pairs, then the GNSS fixes'
columns and every position's lat/lon and net-frame columns (:mod:`sim.outputs.georef`, which
writes the truth's net-frame fields below among them). The dynamic world's truth has columns
the kinematic one has not (course, sideslip, ...): optional fields, None (and no column) in the
kinematic world, so its files and fingerprints keep their columns."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

_IN_MEMORY = {"in_file": False}
_DYNAMIC = {"optional": True}  # only the dynamic world has it (None otherwise)


@dataclass(eq=False)
class Trace:
    """One value per simulation step. Positions in the localizer's local east/north frame
    (tangent plane at the last fix) [m] unless said otherwise; estimates NaN before the outage."""

    t: np.ndarray                  # [s] time of the step
    route_pos: np.ndarray          # [m] route position of the front bumper (SUMO)
    truth_x: np.ndarray            # [m] true rear-axle position, east
    truth_y: np.ndarray            # [m] north
    truth_psi: np.ndarray          # [rad] true heading, net frame, CCW from +x, unwrapped
    speed: np.ndarray              # [m/s] SUMO's speed
    front_wheel_angle: np.ndarray  # [rad] the truth's front-wheel angle
    yaw_rate: np.ndarray           # [rad/s] the truth's yaw rate
    est_t: np.ndarray              # [s] time of the estimate standing after the step
    dr_x: np.ndarray               # [m] dead reckoning
    dr_y: np.ndarray               # [m]
    mm_x: np.ndarray               # [m] the paper's arc-length map matching
    mm_y: np.ndarray               # [m]
    outage: np.ndarray             # bool: in the GPS outage (the paper's localizer estimates)
    end_of_map: np.ndarray         # bool: the matched point has reached the end of the map
    can_faults: np.ndarray         # [-] CAN faults injected at the step (int)
    truth_net_x: np.ndarray = field(metadata=_IN_MEMORY)  # [m] true position, net frame
    truth_net_y: np.ndarray = field(metadata=_IN_MEMORY)  # [m]
    # the dynamic world's (sim.world.vehicle_world.DynamicWorld.columns)
    truth_course: np.ndarray | None = field(default=None, metadata=_DYNAMIC)
    """[rad] direction of the rear axle's velocity, net frame (heading + sideslip)"""
    truth_sideslip: np.ndarray | None = field(default=None, metadata=_DYNAMIC)
    """[rad] rear-axle sideslip (< 0 turning left: the rear slides outwards)"""
    truth_lat_accel: np.ndarray | None = field(default=None, metadata=_DYNAMIC)
    """[m/s²] lateral acceleration of the centre of gravity, body y"""
    truth_lon_accel: np.ndarray | None = field(default=None, metadata=_DYNAMIC)
    """[m/s²] longitudinal acceleration of the centre of gravity, body x"""
    truth_speed: np.ndarray | None = field(default=None, metadata=_DYNAMIC)
    """[m/s] horizontal speed of the body (SUMO's speed is along the road's surface)"""
    truth_grade: np.ndarray | None = field(default=None, metadata=_DYNAMIC)
    """[-] road grade dz/ds at the rear axle (> 0 climbing)"""
    others: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    """The other localizers' estimates by name: (x, y) [m]."""

    def columns(self, in_file: bool = False) -> list[str]:
        """The column names; ``in_file``: only those ``traces.parquet`` holds, in its order."""
        names = [f.name for f in dataclasses.fields(self) if f.name != "others"
                 and (not in_file or f.metadata.get("in_file", True))
                 and getattr(self, f.name) is not None]
        return names + [f"{name}_{axis}" for name in self.others for axis in ("x", "y")]

    def __getitem__(self, column: str) -> np.ndarray:
        name, _, axis = column.rpartition("_")
        if name in self.others and axis in ("x", "y"):
            return self.others[name][axis == "y"]
        if (column == "others" or column not in self.__dataclass_fields__
                or getattr(self, column) is None):
            raise KeyError(column)
        return getattr(self, column)

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns())

    def items(self) -> Iterator[tuple[str, np.ndarray]]:
        return ((c, self[c]) for c in self.columns())


class TraceLog:
    """The loop's columns, a block at a time; :meth:`column` joins a column's blocks."""

    def __init__(self) -> None:
        self._blocks: dict[str, list[np.ndarray]] = {}

    def add(self, **columns: np.ndarray) -> None:
        for name, values in columns.items():
            self._blocks.setdefault(name, []).append(values)

    def column(self, name: str) -> np.ndarray:
        return np.concatenate(self._blocks[name])

    def optional(self, name: str) -> np.ndarray | None:
        """The column, or None if the loop never logged it."""
        return self.column(name) if name in self._blocks else None
