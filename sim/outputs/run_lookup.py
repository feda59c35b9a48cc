"""Finding a finished run's folder from what a user types: a run name under
``results/runs/``, ``latest`` (the newest run there), or the path of a run folder."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from sim.errors import ConfigError, display_path
from sim.outputs.run_folder import RUN_NAME

LATEST = "latest"


def runs_parent(results_dir: Path | None = None) -> Path:
    from sim.outputs.results import default_results_dir

    return (results_dir or default_results_dir()) / "runs"


def run_folders(parent: Path) -> list[Path]:
    """The finished runs under ``parent`` (folders with a manifest), oldest first."""
    if not parent.is_dir():
        return []
    found = [p for p in parent.iterdir() if p.is_dir() and not p.name.startswith(".")
             and (p / "manifest.json").is_file()]
    return sorted(found, key=lambda p: ((p / "manifest.json").stat().st_mtime_ns, p.name))


def find_run(spec: str, results_dir: Path | None = None, option: str = "RUN") -> Path:
    """The folder of run ``spec``; an unknown run is a :class:`ConfigError` naming ``option``
    and the runs there are."""
    parent = runs_parent(results_dir)
    folders = run_folders(parent)
    if spec == LATEST:
        if not folders:
            raise ConfigError(option, spec, f"no finished run in {display_path(parent)}")
        return folders[-1]
    if RUN_NAME.fullmatch(spec) and ".." not in spec and (parent / spec / "manifest.json"
                                                         ).is_file():
        return parent / spec
    path = Path(spec)
    if (path / "manifest.json").is_file():
        return path
    if path.is_dir():
        raise ConfigError(option, spec, "this folder is not a run folder (no manifest.json)")
    known = ", ".join(p.name for p in folders[-5:]) or "none"
    raise ConfigError(option, spec, f"no run of that name in {display_path(parent)} "
                      f"(the latest: {known}; or give a run folder's path)")


def read_manifest(folder: Path) -> dict[str, Any]:
    """A run folder's manifest; unreadable is a :class:`ConfigError` naming the file."""
    path = folder / "manifest.json"
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ConfigError(path, "", f"not a readable manifest: {exc}") from None
    if not isinstance(data, dict):
        raise ConfigError(path, "", "not a manifest (a JSON object)")
    return data
