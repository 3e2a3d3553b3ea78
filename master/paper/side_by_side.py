"""Tasks made side by side: where the system can fork, by a ``concurrent.futures`` process pool of one
process per core, each taking the next task (give the longest first) until none is left; elsewhere
one after the other.

The pool is forked once every task is known, so that its processes inherit what the tasks need (a
run's table, the figures' modules and fonts) rather than receiving a copy of it: a task travels to
them as its number in the list they inherited. One process per core, not per task: more processes
than cores would only take turns, and each fork costs its copied pages. Each task returns the file
or files it wrote.
"""

from __future__ import annotations

import gc
import multiprocessing
import os
import sys
import traceback
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

import master.errors as errors
from master.errors import ExocosimError

Task = tuple[Callable[..., Path | list[Path]], tuple]
_inherited: list[Task] = []   # the tasks, as the pool's processes find them when forked


class TaskError(ExocosimError):
    """Tasks that failed; the message says why, one reason per task, in the tasks' order."""


class SideBySide:
    """Tasks to make side by side: :meth:`add` them, then :meth:`run` them.

    =======  ======================================================================
    workers  the most processes to fork (default: the cores this process may use)
    =======  ======================================================================
    """

    def __init__(self, workers: int | None = None):
        self._tasks: list[Task] = []
        self._workers = workers or _cores()

    def add(self, make: Callable[..., Path | list[Path]], *args: Any) -> None:
        """A task: ``make(*args)``, which returns the file or files it wrote."""
        self._tasks.append((make, args))

    def run(self) -> list[Path]:
        """Make every task; the files written, in the tasks' order, or a TaskError naming why
        each failed task failed (the others are made all the same). Interrupted (Ctrl-C, or
        SIGTERM as the command line turns it into one), it ends the pool's processes at once."""
        if hasattr(os, "fork") and self._tasks:
            answers = self._answers()
        else:
            answers = [_answer(task) for task in self._tasks]
        failed = [a["error"] for a in answers if "error" in a]
        if failed:
            raise TaskError("; ".join(failed))
        return [Path(p) for a in answers for p in a["written"]]

    def _answers(self) -> list[dict]:
        _inherited[:] = self._tasks
        gc.freeze()   # the processes' garbage collections then skip every object made so far
        running = set(multiprocessing.active_children())
        pool = ProcessPoolExecutor(min(self._workers, len(self._tasks)),
                                   mp_context=multiprocessing.get_context("fork"),
                                   initializer=_start)
        try:
            with errors.interrupts_held():   # a fork pool forks all its processes at the first task
                futures = [pool.submit(_made, i) for i in range(len(self._tasks))]
            processes = set(multiprocessing.active_children()) - running
            try:
                return [_result(future, make) for future, (make, _) in zip(futures, self._tasks)]
            except BaseException:
                for process in processes:
                    process.terminate()
                raise
        finally:
            pool.shutdown(cancel_futures=True)
            _inherited.clear()


def _cores() -> int:
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _start() -> None:
    """A pool's process: its parent's handling of Ctrl-C and SIGTERM, and no garbage collection:
    it lives for a few tasks, and what they leave goes with it."""
    errors.own_interrupts()
    gc.disable()


def _made(index: int) -> dict:
    return _answer(_inherited[index])


def _result(future, make: Callable) -> dict:
    try:
        return future.result()
    except BrokenProcessPool:   # e.g. a crash in compiled code; the tasks not yet made fail too
        name = getattr(make, "__name__", None) or getattr(getattr(make, "func", None), "__name__", "a task")
        return {"error": f"{name}: its process ended without an answer"}


def _answer(task: Task) -> dict:
    """Make one task: the files it wrote, or why not: the one-line reason where the result lacks
    what it needs, a traceback for a bug (and the other tasks are made)."""
    make, args = task
    try:
        made = make(*args)
    except ExocosimError as error:
        return {"error": str(error)}
    except Exception:  # noqa: BLE001 - reported, and the other tasks are made
        traceback.print_exc()
        sys.stderr.flush()
        return {"error": "failed (see the error above)"}
    return {"written": [str(p) for p in (made if isinstance(made, list) else [made])]}
