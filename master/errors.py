"""The errors of exocosim and the exit codes of its command line, defined once.

Every error a user can meet is an :class:`ExocosimError` with a one-line message. Two kinds:

- :class:`UsageError`: a mistake in what the user asked for (a scenario, a command, a file); nothing
  was simulated, or what was simulated is kept. Exit code 2.
- :class:`RunFailure`: the simulation itself failed (an FMU call failed, a value diverged); the rows
  computed so far are kept. Exit code 1.
"""

from __future__ import annotations

import re
import sys

EXIT_OK = 0
EXIT_FAILURE = 1       # the simulation failed; partial results are kept
EXIT_USAGE = 2         # a mistake in the scenario or the command
EXIT_INTERRUPTED = 130  # Ctrl-C (or SIGTERM) before any result existed


class ExocosimError(Exception):
    """Any error exocosim reports to its user, in one line."""

    exit_code = EXIT_FAILURE


class UsageError(ExocosimError, ValueError):
    """A scenario, command or file that cannot be used as written."""

    exit_code = EXIT_USAGE


class RunFailure(ExocosimError, RuntimeError):
    """A simulation that stopped early: an FMU failed or a value diverged."""

    exit_code = EXIT_FAILURE


def one_line(message: str) -> str:
    """``message`` as the one line it is printed as: the control characters a user's value may
    carry into it (a line break, a carriage return, a tab) written as escapes, ``\\r``."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in message)


def unreadable(error: BaseException) -> str:
    """Why a file could not be parsed, without quoting any of it: a parser's message often ends
    with the offending line (of any file a scenario names, /etc/passwd as well). Keeps the row and
    column counts of a CSV parse error, else only the kind of error."""
    text = str(error)
    found = re.search(r"Row #(\d+): (Expected \d+ columns?, got \d+)", text)
    if found:
        return f"{type(error).__name__}: row {found.group(1)}: {found.group(2).lower()}"
    found = re.search(r"\bline (\d+)", text)
    return f"{type(error).__name__} near line {found.group(1)}" if found else type(error).__name__


# Ctrl-C and SIGTERM, remembered: a KeyboardInterrupt raised where Python cannot pass it on (inside
# a callback from C, such as an FMU's logger) would otherwise be lost, and the run would go on.
_interrupted = False


def interrupt(signum: int | None = None, frame: object = None) -> None:
    """The handler of SIGINT and SIGTERM: remember the request and raise KeyboardInterrupt."""
    global _interrupted
    _interrupted = True
    raise KeyboardInterrupt


def unraisable(hook: "sys.UnraisableHookArgs") -> None:
    """``sys.unraisablehook`` while exocosim runs: a KeyboardInterrupt that the signal raised inside a
    finalizer (a ``__del__``, where Python cannot pass it on) is already remembered and will stop
    the run at the next :func:`check_interrupt`; printing it as "Exception ignored" would only add
    a traceback to the one-line message. Anything else goes to Python's own hook."""
    if isinstance(hook.exc_value, KeyboardInterrupt) and _interrupted:
        return
    sys.__unraisablehook__(hook)


def check_interrupt() -> None:
    """Raise KeyboardInterrupt again if an interruption was asked for and not yet handled."""
    if _interrupted:
        raise KeyboardInterrupt


def interrupt_requested() -> bool:
    """Whether an interruption was asked for and not yet handled."""
    return _interrupted


def interrupt_handled() -> None:
    """The interruption has stopped what it was meant to stop."""
    global _interrupted
    _interrupted = False
