"""The errors of exocosim and the exit codes of its command line, defined once.

Every error a user can meet is an :class:`ExocosimError` with a one-line message. Two kinds:

- :class:`UsageError`: a mistake in what the user asked for (a scenario, a command, a file); nothing
  was simulated, or what was simulated is kept. Exit code 2.
- :class:`RunFailure`: the simulation itself failed (an FMU call failed, a value diverged); the rows
  computed so far are kept. Exit code 1.
"""

from __future__ import annotations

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
