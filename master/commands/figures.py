"""The figures and summary of one ``exocosim run``, made by a process that starts with the run.

An application registers the figures of the runs it covers (:mod:`master.applications`); loading
their module (matplotlib, MuJoCo and the drawing code) is a large part of the figures' time. Where
the system can fork, a ``multiprocessing`` process loads it on another core while this one binds
the FMUs and simulates, then receives the result file and makes the figures from it (the module may
fork processes of its own for that: they share the process's group, which ends with it). Elsewhere
the figures are made in this process after the run.
"""

from __future__ import annotations

import gc
import importlib
import multiprocessing
import os
import signal
from pathlib import Path

import master.errors as errors
from master.applications import Figures
from master.errors import ExocosimError


class FigureProcess:
    """The process that makes a run's figures; :meth:`make` hands it the result file, and leaving
    the ``with`` block without that ends the process (the run failed or was interrupted)."""

    def __init__(self, figures: Figures) -> None:
        self._module = figures.module
        self._process = None
        if not hasattr(os, "fork"):
            return
        context = multiprocessing.get_context("fork")
        self._connection, theirs = context.Pipe()
        self._process = context.Process(target=_serve, args=(self._module, theirs, self._connection))
        with errors.interrupts_held():
            self._process.start()
            os.setpgid(self._process.pid, self._process.pid)   # its group: it and its own processes
        theirs.close()

    def __enter__(self) -> FigureProcess:
        return self

    def __exit__(self, kind, error, trace) -> None:
        self.close()

    def close(self) -> None:
        """End the process without figures (none are wanted, or the run failed)."""
        if self._process is None:
            return
        with errors.interrupts_held():   # none is left running
            try:
                os.killpg(self._process.pid, signal.SIGTERM)
            except ProcessLookupError:   # it has ended already
                pass
            self._process.join()
        self._end()

    def make(self, result_file: Path) -> list[Path]:
        """The figures and summary of the run in ``result_file``, written beside it; an
        ExocosimError (one line) if they cannot be made."""
        if self._process is None:
            return _report(self._module, result_file)
        try:
            self._connection.send(result_file)
            answer = self._connection.recv()
        except (BrokenPipeError, EOFError):   # close() then reaps it
            raise ExocosimError("the figures' process ended without an answer") from None
        self._process.join()
        self._end()
        if "error" in answer:
            raise ExocosimError(answer["error"])
        return answer["written"]

    def _end(self) -> None:
        self._connection.close()
        self._process.close()
        self._process = None


def _report(module: str, result_file: Path) -> list[Path]:
    # matplotlib and MuJoCo: loaded for a run with figures only
    return importlib.import_module(module).report([result_file], result_file.parent)


def _serve(module: str, connection, parents) -> None:
    """In the process: load the figures' module, wait for the result file (none: the run failed
    and ends this process), make the figures and answer; ``parents`` is the pipe's other end."""
    errors.own_interrupts()
    parents.close()   # so that the pipe ends with the run, however the run ends
    # Loaded while the run goes on. The garbage collector would go through the modules' objects
    # again and again as they are made; they live as long as the process, so they are made
    # without it and then left out of its collections.
    gc.disable()
    importlib.import_module(module).warm_up()
    gc.freeze()
    gc.enable()
    try:
        result_file = connection.recv()
    except EOFError:   # the run ended without a result (and without ending this process)
        return
    try:
        answer = {"written": _report(module, result_file)}
    except Exception as error:  # noqa: BLE001 - the run's figures are a by-product
        answer = {"error": str(error)}
    connection.send(answer)
