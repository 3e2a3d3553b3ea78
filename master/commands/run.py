"""``exocosim run``: run a scenario, write its results, and the figures an application has for it."""

from __future__ import annotations

import argparse
import gc
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import master
import master.locations as locations
import master.applications as applications
from master.commands.figures import FigureProcess
from master.commands.progress import ProgressBar
from master.errors import EXIT_FAILURE, EXIT_OK, RunFailure

if TYPE_CHECKING:
    from master.cosim.scenario import Scenario


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", type=locations.scenario_file,
                        help="a scenario file, or the name of a shipped one (NAME for scenarios/NAME.yaml)")
    parser.add_argument("--out", type=Path, default=None,
                        help="folder of the result files and figures "
                             "(default: results/SCENARIO_NAME/)")
    parser.add_argument("--no-figures", action="store_true",
                        help="write the results only, no figures and summary")
    parser.add_argument("--video", action="store_true",
                        help="also write the run's replay video beside its results "
                             "(as `exocosim replay`)")
    add_overrides(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def add_overrides(parser: argparse.ArgumentParser) -> None:
    """The ``--set NAME=VALUE`` option of every command that loads a scenario."""
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="NAME=VALUE",
                        help="override a parameter (fmu.variable=value, value in YAML) or a "
                             "scenario key (stop=2, algorithm.name=jacobi); repeatable")


def command(args: argparse.Namespace) -> int:
    """Read the scenario, check where its results go, and run it; returns the exit code."""
    # The modules the run loads, its scenario and its bound system live as long as the run: they
    # are made without the garbage collector, which would go through them again and again as
    # they are made, and are then left out of its collections while the run goes on (_run).
    gc.disable()
    try:
        return _command(args)
    finally:
        gc.unfreeze()
        gc.enable()


def _command(args: argparse.Namespace) -> int:
    from master.cosim import results

    loaded = master.load_scenario(args.scenario, args.overrides)
    out_dir = args.out if args.out is not None else Path("results") / args.scenario.stem
    output = results.target(out_dir, loaded.output or f"{args.scenario.stem}.csv")
    results.check_writable(output)
    drawn = None if args.no_figures else applications.figures_for(loaded)
    if drawn is None:
        return _run(args, loaded, output, None)
    # Started before the FMUs are bound: it loads the figures' code meanwhile.
    with FigureProcess(drawn) as figures:
        return _run(args, loaded, output, figures)


def _run(args: argparse.Namespace, loaded: Scenario, output: Path,
         figures: FigureProcess | None) -> int:
    from master.cosim import results, simulation

    system = master.bind(loaded)   # a mistake found here leaves the output folder untouched
    gc.freeze()
    gc.enable()
    with results.FolderLock(output.parent):
        bar = None if args.quiet or not sys.stderr.isatty() else \
            ProgressBar(loaded.start, loaded.stop)
        result = simulation.run(system, bar, output)
        if bar:
            bar.close()
    if result.path is None:
        kept = f" (a previous result in {output} is kept)" if output.exists() else ""
        raise RunFailure(f"{result.message}; nothing written{kept}")
    path = args.results_file = result.path
    for warning in result.warnings:
        print(f"exocosim run: warning: {warning}", file=sys.stderr)
    summary = _summary(result.statistics, bool(system.bonds))
    if result.completed:
        if result.message:  # an FMU ended the run early
            print(f"exocosim run: note: {result.message}", file=sys.stderr)
        print(f"{summary}; results: {path}")
        if figures:
            _figures(figures, path)
        return EXIT_OK
    print(f"exocosim run: {result.message}", file=sys.stderr)
    print(f"{result.status}: {summary}; partial results: {path}")
    return EXIT_FAILURE


def _summary(stats: dict, bonds: bool) -> str:
    factor = stats.get("real_time_factor") or 0.0
    summary = (f"{stats['simulated_time']:.6g} s simulated in {stats['wall_time']:.3g} s "
               f"({factor:.3g}x real time), {stats['steps']} steps")
    if stats["rollbacks"]:
        summary += f", {stats['rollbacks']} rollbacks (at most {stats['iterations_max']} passes)"
    if stats["unconverged_steps"]:
        summary += f", {stats['unconverged_steps']} steps not converged"
    if bonds:
        summary += f", energy residual {stats['energy_residual']:.3g} J"
    else:
        summary += ", no energy residual (no power bond: no FMUs exchange force and velocity)"
    return summary


def _figures(figures: FigureProcess, result_file: Path) -> None:
    """The report's figures and summary for one run, beside its results (a run's figures are a
    by-product: if they cannot be made, say so and keep the results)."""
    try:
        written = figures.make(result_file)
    except Exception as error:  # noqa: BLE001 - the run itself succeeded
        print(f"exocosim run: no figures: {error}", file=sys.stderr)
        return
    print(f"figures and summary: {', '.join(p.name for p in written)} in {result_file.parent}")
