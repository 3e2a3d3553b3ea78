"""The ``exocosim`` command line: argument parsing and dispatch only.

Every command lives in its own module (``add_arguments`` and ``command``); this module registers
them, runs the one asked for and turns its errors into one line and an exit code
(:mod:`master.errors`): 0 success, 2 a mistake in the scenario or command, 1 a simulation or FMU
failure (partial results are kept), 130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import signal
import sys

import master.errors as errors
from master.errors import EXIT_INTERRUPTED, EXIT_OK, ExocosimError

# command -> (module, help); each module has add_arguments(parser) and command(args).
COMMANDS = {
    "build": ("master.fmu.build", "build the FMUs that are missing or stale"),
    "run": ("master.commands.run", "run a scenario and write its results"),
    "show": ("master.commands.show",
             "print a scenario as it runs, every value with where it came from"),
    "init": ("master.commands.init", "copy the shipped scenarios into a folder, to edit them"),
    "variables": ("master.commands.variables", "list an FMU's variables"),
    "validate": ("master.commands.validate",
                 "check FMUs: FMPy's validation and a short standalone run"),
    "export-ssp": ("master.commands.export_ssp", "write a scenario as an SSP file"),
    "identify": ("master.paper.identify",
                 "make the drilling demonstration and identify its kinematic synergies"),
    "study": ("master.view.study", "run all studies of the paper's evaluation and write their report"),
    "report": ("master.view.report_page", "figures, summary and report.html from result files"),
    "static-opt": ("master.paper.static_optimization",
                   "static optimization of a run's motion: the activations with the least sum(u^2)"),
    "equilibrium": ("master.paper.equilibrium",
                    "the initial posture and activations at which a scenario starts at rest"),
    "replay": ("master.view.replay", "an MP4 video (or still images) of a run in 3D"),
    "view": ("master.view.web",
             "one self-contained HTML page of a run: 3D scene, time slider, plots"),
    "plot": ("master.view.plot", "plot recorded variables of a run"),
    "sweep": ("master.sweep.runner", "run a parameter sweep on a local or remote Dask cluster"),
    "optimize": ("master.sweep.optimize",
                 "optimize a design with Optuna, its trials on a local or remote Dask cluster"),
}


def parser(command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser: every command, with the options of ``command`` (of every command if
    None). Only the modules of those commands are imported, so a command loads what it needs."""
    top = argparse.ArgumentParser(prog="exocosim", description="Co-simulation of an upper-limb "
                                  "human, an arm exoskeleton and a power tool (FMI 2.0).")
    top.add_argument("-v", "--verbose", action="store_true", help="show the FMUs' info messages")
    commands = top.add_subparsers(dest="command", required=True)
    for name, (module, help_text) in COMMANDS.items():
        sub = commands.add_parser(name, help=help_text)
        if command in (None, name):
            _module(name).add_arguments(sub)
    return top


def _module(name: str):
    return importlib.import_module(COMMANDS[name][0])


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``exocosim`` console script; returns the exit code."""
    # SIGTERM as Ctrl-C: a run stops the same way (partial results kept, FMUs freed).
    previous = {s: signal.signal(s, errors.interrupt) for s in (signal.SIGINT, signal.SIGTERM)}
    previous_hook, sys.unraisablehook = sys.unraisablehook, errors.unraisable
    try:
        return _main(argv)
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        sys.unraisablehook = previous_hook
        errors.interrupt_handled()


def _main(argv: list[str] | None) -> int:
    command = "exocosim"
    try:
        argv = sys.argv[1:] if argv is None else argv
        asked = next((a for a in argv if not a.startswith("-")), None)   # the command's name
        args = parser(asked if asked in COMMANDS else None).parse_args(argv)
        command = f"exocosim {args.command}"
        logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING,
                            format="%(name)s: %(message)s")
        code = _module(args.command).command(args)
        if code == EXIT_OK and getattr(args, "video", False):   # run --video
            code = _module("replay").after_run(args)
        return code
    except ExocosimError as error:
        print(f"{command}: {errors.one_line(str(error))}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print(f"{command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader (e.g. `| head`) stopped reading: not an error of ours.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
