"""The sweep's field namespace (``--vary`` and ``--set``): the files a sweep reads
(:class:`SweepInputs`), every field name a user may write (:func:`namespace`: aliases, profile
paths, ``scenario.`` paths) and what a name stands for (:func:`resolve_field`). The grammar is
described in :mod:`sim.sweep.grid`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim.errors import ConfigError, display_path
from sim.scenario.loading import TRAFFIC_SCALARS, Scenario, load_scenario
from sim.scenario.overrides import close_matches, dotted_leaves, lookup
from sim.scenario.sensor_profile import load_profile, optional_defaults
from sim.scenario.toml_table import load_toml

SCENARIO_PREFIX = "scenario."
ALIASES: dict[str, str] = {
    "speed_scale": "variation.speed_scale",
    "map_offset_m": "map.offset_m",
    "map_noise_std_m": "map.vertex_noise_std_m",
    "batch_size": "localizer.batch_size",
    "outage_start_m": "scenario.outage.start_m",
    "traffic_scale": "scenario.traffic.scale",
    # a maneuver's [traffic] scalars, or its geometry's: no scenario. prefix needed
    **{key: SCENARIO_PREFIX + key for key in TRAFFIC_SCALARS},
}


@dataclass(frozen=True)
class SweepInputs:
    """The files a sweep reads, loaded once: the profile and the chosen scenarios."""

    profile_path: Path
    profile_data: dict[str, Any]
    scenarios: tuple[Scenario, ...]
    scenario_data: tuple[dict[str, Any], ...]

    @classmethod
    def load(cls, profile_path: Path, scenarios: list[Scenario]) -> SweepInputs:
        return cls(profile_path, load_toml(profile_path), tuple(scenarios),
                   tuple(load_toml(s.path) for s in scenarios))


@dataclass(frozen=True)
class Field:
    """One field of the namespace: ``name`` as the user wrote it (the table's column), ``target``
    the dotted path it resolves to (``scenario.`` prefix for maneuver-file fields)."""

    name: str
    target: str
    integer: bool = False
    boolean: bool = False  # a true/false field: values true, false

    @property
    def on_scenario(self) -> bool:
        return self.target.startswith(SCENARIO_PREFIX)

    @property
    def key(self) -> str:
        """The dotted key inside its file."""
        return self.target[len(SCENARIO_PREFIX):] if self.on_scenario else self.target


def is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def scenario_defaults(scenario: Scenario) -> dict[str, Any]:
    """The maneuver fields an override may set though the file leaves them out: the
    ``[traffic]`` scalars of a scenario in traffic (its geometry's, or the defaults)."""
    t = scenario.traffic
    if t is None:
        return {}
    return dict(zip(TRAFFIC_SCALARS, (t.scale, t.warmup_s, t.max_wait_s), strict=True))


def _sweepable(value: Any) -> bool:
    """A number, or a true/false switch (swept as ``true,false``)."""
    return isinstance(value, int | float)


def namespace(inputs: SweepInputs, numeric_only: bool) -> list[str]:
    """Every field name a user may write: aliases, profile paths, ``scenario.`` paths."""
    in_traffic = any(s.traffic is not None for s in inputs.scenarios)
    names = [a for a, target in ALIASES.items()  # traffic fields only where there is traffic
             if in_traffic or not target.startswith(f"{SCENARIO_PREFIX}traffic.")]
    profile = {**optional_defaults(), **dict(dotted_leaves(inputs.profile_data))}
    names += [k for k, v in profile.items() if _sweepable(v) or not numeric_only]
    seen: set[str] = set()
    for scenario, data in zip(inputs.scenarios, inputs.scenario_data, strict=True):
        for k, v in [*dotted_leaves(data), *scenario_defaults(scenario).items()]:
            if (_sweepable(v) or not numeric_only) and k not in seen:
                seen.add(k)
                names.append(SCENARIO_PREFIX + k)
    return names


def resolve_field(name: str, inputs: SweepInputs, option: str, numeric: bool = True) -> Field:
    """The field ``name`` stands for; it must exist in the profile (or in every chosen scenario
    file), or be a field of the localizer's config (which a profile may leave out), and, for
    ``--vary``, hold a number."""
    name = name.strip()
    target = ALIASES.get(name, name)
    if target.startswith(SCENARIO_PREFIX):
        key = target[len(SCENARIO_PREFIX):]
        files = [(s.path, d, scenario_defaults(s)) for s, d in zip(
            inputs.scenarios, inputs.scenario_data, strict=True)]
    else:
        key = target
        files = [(inputs.profile_path, inputs.profile_data, optional_defaults())]
    existing = None
    for path, data, defaults in files:
        found, value = lookup(data, key)
        if not found and key in defaults:
            found, value = True, defaults[key]
        if not found and key in TRAFFIC_SCALARS and target.startswith(SCENARIO_PREFIX):
            raise ConfigError(option, name, f"{display_path(path)} has no [traffic] (nor its "
                              "geometry.toml): there is no traffic to scale")
        if not found or isinstance(value, dict):
            close = close_matches(name, namespace(inputs, numeric))
            hint = f"; did you mean {' or '.join(close)}?" if close else ""
            where = "" if name == target else f" ({target})"
            raise ConfigError(option, name, f"unknown field{where}: not in "
                              f"{display_path(path)}{hint}")
        if numeric and not _sweepable(value):
            kind = "a list" if isinstance(value, list) else type(value).__name__
            raise ConfigError(option, name, f"not a numeric field ({display_path(path)} holds "
                              f"{kind} {value!r}); only numbers and true/false can be swept")
        existing = value if existing is None else existing
    if isinstance(existing, bool):
        return Field(name, target, boolean=True)
    integer = is_number(existing) and isinstance(existing, int) and _integer_only(
        key, existing, target, inputs)
    return Field(name, target, integer)


def _integer_only(key: str, existing: int, target: str, inputs: SweepInputs) -> bool:
    """Whether the loader accepts only integers for the field: ask it, with a fractional value
    (the loader is the schema)."""
    probe = existing + 0.5
    try:
        if target.startswith(SCENARIO_PREFIX):
            s = inputs.scenarios[0]
            load_scenario(s.path, s.geometry, {key: probe})
        else:
            load_profile(str(inputs.profile_path), {key: probe})
    except ConfigError as exc:
        return exc.field == key and "integer" in exc.message
    return False
