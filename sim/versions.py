"""Installed package versions, arcloc's own code digest and the git commit of the checkout:
recorded in baselines, manifests and sweep run ids."""

from __future__ import annotations

import functools
import hashlib
import subprocess
from pathlib import Path

CHECKOUT = Path(__file__).resolve().parents[1]
"""The folder holding ``sim/`` and ``localizer/`` (a git checkout, or site-packages)."""


@functools.cache
def package_version(name: str) -> str:
    """The installed version of ``name``, or ``"unknown"`` when it is not installed."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(name)
    except PackageNotFoundError:
        return "unknown"


def code_digest() -> str:
    """16 hex digits of the sha256 over every ``sim/`` and ``localizer/`` source file (path and
    bytes): any edit of arcloc's code gives another digest."""
    h = hashlib.sha256()
    for path in sorted([*CHECKOUT.glob("sim/**/*.py"), *CHECKOUT.glob("localizer/**/*.py")]):
        h.update(path.relative_to(CHECKOUT).as_posix().encode() + b"\0" + path.read_bytes())
    return h.hexdigest()[:16]


def git_state(folder: Path = CHECKOUT) -> dict[str, object] | None:
    """``{"commit": <sha>, "dirty": bool}`` of the git checkout holding ``folder``, or None when
    it is not one (an installed package) or git is not available."""
    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(folder), *args], capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()

    try:
        commit = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--untracked-files=no", "--", "sim",
                         "localizer"))
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": commit, "dirty": dirty}
