"""Target speed as a piecewise-linear function of route position."""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from sim.errors import ConfigError
from sim.scenario.position_reference import read_position_list
from sim.scenario.toml_table import Table

if TYPE_CHECKING:
    from sim.scenario.position_reference import Resolve

MPH_TO_MPS = 0.44704
MAX_ROAD_SPEED_MPS = 70.0  # [m/s] ~250 km/h: no passenger car on a public road goes faster


MAX_ROUTE_M = 100_000.0  # [m] a route position beyond 100 km is a typo


@dataclass(frozen=True)
class SpeedProfile:
    """Target speed [m/s] at route positions [m], linear in between, constant beyond the ends."""

    position_m: tuple[float, ...]
    speed_mps: tuple[float, ...]
    source: str = ""

    @classmethod
    def from_table(cls, table: Table, resolve: Resolve | None = None) -> SpeedProfile:
        """Read ``[speed_profile]``; ``resolve`` turns position references into route metres
        (:mod:`sim.scenario.position_reference`)."""
        positions = read_position_list(table, "position_m", resolve, min_length=1, minimum=0.0,
                                       maximum=MAX_ROUTE_M, unit="m")
        if table.has("speed_mph") == table.has("speed_mps"):
            raise table.error("speed_mph", "give exactly one of speed_mph or speed_mps")
        if table.has("speed_mph"):
            key, factor = "speed_mph", MPH_TO_MPS
        else:
            key, factor = "speed_mps", 1.0
        raw = table.number_list(key, min_length=1, minimum=0.0, unit=key[6:])
        table.finish()
        if len(raw) != len(positions):
            raise table.error(key, f"has {len(raw)} values but position_m has {len(positions)}")
        for i in range(1, len(positions)):
            if positions[i] <= positions[i - 1]:
                raise table.error(f"position_m[{i}]", "positions must increase strictly")
        speeds = [v * factor for v in raw]
        for i, v in enumerate(speeds):
            if v > MAX_ROAD_SPEED_MPS:
                raise table.error(f"{key}[{i}]", f"{raw[i]:g} is faster than any car on a road "
                                  f"(max {MAX_ROAD_SPEED_MPS / factor:.0f})")
        return cls(tuple(positions), tuple(speeds), table.source)

    def at(self, position_m: float) -> float:
        """Target speed [m/s] at ``position_m`` [m]."""
        p, v = self.position_m, self.speed_mps
        if position_m <= p[0]:
            return v[0]
        if position_m >= p[-1]:
            return v[-1]
        i = bisect_right(p, position_m)
        f = (position_m - p[i - 1]) / (p[i] - p[i - 1])
        return v[i - 1] + f * (v[i] - v[i - 1])

    def scaled(self, factor: float) -> SpeedProfile:
        """The same profile with every speed multiplied by ``factor``."""
        return SpeedProfile(self.position_m, tuple(v * factor for v in self.speed_mps),
                            self.source)

    def check_covers(self, start_m: float, end_m: float, source: str | Path) -> None:
        """The profile must move the car over [start, end]: no zero target speed inside it."""
        if self.position_m[0] > start_m or self.position_m[-1] < end_m:
            raise ConfigError(source, "speed_profile.position_m",
                              f"must cover route positions {start_m:g}..{end_m:g} m, covers "
                              f"{self.position_m[0]:g}..{self.position_m[-1]:g} m")
        for p, v in zip(self.position_m, self.speed_mps, strict=True):
            if start_m <= p < end_m and v <= 0.5:
                raise ConfigError(source, "speed_profile",
                                  f"target speed {v:.2f} m/s at {p:g} m: the car would stop "
                                  "before the end of the run (need > 0.5 m/s)")
