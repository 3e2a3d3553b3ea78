"""master/paper/side_by_side.py: tasks made by a few forked processes, each task once."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from master.errors import ExocosimError
from master.paper.side_by_side import SideBySide, TaskError


def write(path: Path, text: str) -> Path:
    """A task: append a line naming the process that made it (one file per task)."""
    with open(path, "a") as handle:
        handle.write(f"{text} {os.getpid()}\n")
    return path


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_every_task_is_made_once_and_answered_in_order(tmp_path, workers):
    tasks = SideBySide(workers)
    paths = [tmp_path / f"t{i}.txt" for i in range(7)]
    for i, path in enumerate(paths):
        tasks.add(write, path, f"task {i}")
    assert tasks.run() == paths
    lines = [path.read_text().splitlines() for path in paths]
    assert all(len(made) == 1 for made in lines)          # each task once
    makers = {line[0].split()[-1] for line in lines}
    assert str(os.getpid()) not in makers                 # by the forked processes
    assert len(makers) <= workers


def test_a_task_that_fails_is_named_and_the_others_are_made(tmp_path):
    def lacking(path: Path) -> Path:
        raise ExocosimError(f"{path.name}: nothing to draw")

    tasks = SideBySide(2)
    tasks.add(write, tmp_path / "a.txt", "a")
    tasks.add(lacking, tmp_path / "b.txt")
    tasks.add(write, tmp_path / "c.txt", "c")
    tasks.add(lacking, tmp_path / "d.txt")
    with pytest.raises(TaskError, match="^b.txt: nothing to draw; d.txt: nothing to draw$"):
        tasks.run()
    assert (tmp_path / "a.txt").is_file() and (tmp_path / "c.txt").is_file()


def test_a_task_with_a_bug_is_reported_and_the_others_are_made(tmp_path, capfd):
    def broken(path: Path) -> Path:
        raise ZeroDivisionError("division by zero")

    tasks = SideBySide(2)
    tasks.add(broken, tmp_path / "x.txt")
    tasks.add(write, tmp_path / "y.txt", "y")
    with pytest.raises(TaskError, match=r"^failed \(see the error above\)$"):
        tasks.run()
    assert "ZeroDivisionError" in capfd.readouterr().err
    assert (tmp_path / "y.txt").is_file()


def test_without_fork_the_tasks_are_made_here_in_order(tmp_path, monkeypatch):
    monkeypatch.delattr(os, "fork")
    tasks = SideBySide(2)
    paths = [tmp_path / f"t{i}.txt" for i in range(3)]
    for path in paths:
        tasks.add(write, path, "here")
    assert tasks.run() == paths
    assert {p.read_text().split()[-1] for p in paths} == {str(os.getpid())}


def test_no_tasks_is_no_files():
    assert SideBySide().run() == []


def ended(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def test_an_interrupted_caller_ends_the_processes_at_once(tmp_path):
    import signal
    import time

    def interrupt(signum, frame):   # once both processes are at work
        if len(list(tmp_path.glob("*.pid"))) == 2:
            raise KeyboardInterrupt

    def slow(path: Path) -> Path:
        (tmp_path / f"{os.getpid()}.pid").touch()
        time.sleep(30)
        return write(path, "late")

    tasks = SideBySide(2)
    for i in range(2):
        tasks.add(slow, tmp_path / f"s{i}.txt")
    previous = signal.signal(signal.SIGALRM, interrupt)
    signal.setitimer(signal.ITIMER_REAL, 0.2, 0.2)
    start = time.monotonic()
    try:
        with pytest.raises(KeyboardInterrupt):
            tasks.run()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert time.monotonic() - start < 10
    workers = [int(p.stem) for p in tmp_path.glob("*.pid")]
    assert len(workers) == 2 and all(ended(pid) for pid in workers)
    assert not list(tmp_path.glob("s*.txt"))


def test_a_process_that_dies_is_named_by_its_task(tmp_path):
    def dies(path: Path) -> Path:
        os._exit(3)

    tasks = SideBySide(1)
    tasks.add(dies, tmp_path / "d.txt")
    with pytest.raises(TaskError, match="^dies: its process ended without an answer$"):
        tasks.run()
