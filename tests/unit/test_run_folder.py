"""Run folders replaced whole or left as they were; one writer per name; safe names."""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.errors import ArclocError, ConfigError
from sim.outputs.run_folder import RunFolder, check_run_name


def _write(folder: Path, **files: str) -> None:
    for name, text in files.items():
        (folder / name).write_text(text)


def test_a_published_run_replaces_the_previous_folder_whole(tmp_path: Path) -> None:
    with (folder := RunFolder(tmp_path, "r")) as staging:
        _write(staging, **{"summary.csv": "A", "a.png": "A"})
        assert not (tmp_path / "r").exists()  # nothing visible before publishing
        folder.publish()
    with (folder := RunFolder(tmp_path, "r")) as staging:
        _write(staging, **{"summary.csv": "B", "b.png": "B"})
        folder.publish()
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == ["b.png", "summary.csv"]
    assert (tmp_path / "r" / "summary.csv").read_text() == "B"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".r.staging")] == []


def test_a_failed_run_leaves_the_previous_results_as_they_were(tmp_path: Path) -> None:
    with (folder := RunFolder(tmp_path, "r")) as staging:
        _write(staging, **{"summary.csv": "A", "manifest.json": "A"})
        folder.publish()
    with pytest.raises(RuntimeError), RunFolder(tmp_path, "r") as staging:
        _write(staging, **{"summary.csv": "B"})
        raise RuntimeError("disk full")
    assert {p.name: p.read_text() for p in (tmp_path / "r").iterdir()} == {
        "summary.csv": "A", "manifest.json": "A"}
    assert not list(tmp_path.glob(".r.staging-*"))


def test_a_second_writer_of_the_same_name_is_refused(tmp_path: Path) -> None:
    with RunFolder(tmp_path, "r"):
        with pytest.raises(ArclocError, match="another arcloc run is writing"):
            RunFolder(tmp_path, "r").__enter__()
        with RunFolder(tmp_path, "other"):  # another name is fine
            pass


def test_staging_left_by_a_killed_run_is_cleared(tmp_path: Path) -> None:
    (tmp_path / ".r.staging-99999").mkdir()
    with (folder := RunFolder(tmp_path, "r")) as staging:
        _write(staging, x="1")
        folder.publish()
    assert not (tmp_path / ".r.staging-99999").exists()


@pytest.mark.parametrize("name", ["../x", "../../etc", "/tmp/x", "a/b", "", ".hidden", "..",
                                  "a..b", "x" * 81, "ü"])
def test_names_that_leave_the_runs_folder_are_refused(name: str) -> None:
    with pytest.raises(ConfigError, match="--name"):
        check_run_name(name)


@pytest.mark.parametrize("name", ["paper", "yaw03", "run-2026.12.15_a"])
def test_plain_names_pass(name: str) -> None:
    assert check_run_name(name) == name


def test_a_full_disk_is_one_line_and_the_previous_file_stays(tmp_path: Path) -> None:
    import errno

    from sim.atomic_files import write_atomic

    target = tmp_path / "summary.csv"
    target.write_text("previous\n")

    def full(path: Path) -> None:
        path.write_text("half")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(ArclocError, match="summary.csv: cannot be written: No space left"):
        write_atomic(target, full)
    assert target.read_text() == "previous\n"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.csv"]


def test_fresh_run_names_are_valid_and_distinct_within_one_second() -> None:
    from datetime import UTC, datetime

    from sim.outputs.run_folder import fresh_run_name

    now = datetime(2026, 12, 15, 4, 5, 6, tzinfo=UTC)
    names = {fresh_run_name("paper", now) for _ in range(200)}
    assert len(names) > 190  # 4 random hex digits: a clash in 200 draws is rare, not all
    for name in names:
        assert check_run_name(name) == name
        assert name.startswith("paper-20261215T040506-") and len(name) == len("paper-") + 15 + 5
    # a profile file's odd name still gives a valid run name
    assert check_run_name(fresh_run_name("my profile/ü", now))


def test_a_fresh_folder_never_replaces_another(tmp_path: Path) -> None:
    from sim.outputs.run_folder import fresh_run_folder

    first = fresh_run_folder(tmp_path, "paper")
    second = fresh_run_folder(tmp_path, "paper")
    assert first.name != second.name
    with first as staging:
        _write(staging, **{"summary.csv": "A"})
        first.publish()
    taken = RunFolder(tmp_path, first.name, replace=False)  # as if the name were drawn twice
    with pytest.raises(ArclocError, match="took this folder's name"), taken as staging:
        _write(staging, **{"summary.csv": "B"})
        taken.publish()
    assert (tmp_path / first.name / "summary.csv").read_text() == "A"
    assert not list(tmp_path.glob(f".{first.name}.staging-*"))
    assert not list(tmp_path.glob(".*.lock"))  # fresh names leave no lock files behind


def test_latest_is_not_a_run_name() -> None:
    with pytest.raises(ConfigError, match="reserved"):
        check_run_name("latest")
