"""The ``exocosim`` command line.

Exit codes: 0 success, 2 a user error (bad scenario, unknown FMU, unwritable output), 1 a simulation or
FMU failure (partial results are still written).
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import time
from pathlib import Path

from master.fmu import build
from master.paper import identify, study

EXIT_OK, EXIT_FAILURE, EXIT_USAGE = 0, 1, 2


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``exocosim`` console script; returns the exit code."""
    parser = argparse.ArgumentParser(prog="exocosim", description="Co-simulation of an upper-limb "
                                     "human, an arm exoskeleton and a power tool (FMI 2.0).")
    parser.add_argument("-v", "--verbose", action="store_true", help="show the FMUs' info messages")
    commands = parser.add_subparsers(dest="command", required=True)

    build_parser = commands.add_parser("build", help="build the FMUs that are missing or stale")
    build_parser.add_argument("names", nargs="*", help="FMUs to build (default: all)")
    build_parser.add_argument("--force", action="store_true", help="rebuild even if up to date")

    run_parser = commands.add_parser("run", help="run a scenario and write its results")
    run_parser.add_argument("scenario", type=Path)
    run_parser.add_argument("--out", type=Path, default=None,
                            help="folder of the result files and figures "
                                 "(default: results/SCENARIO_NAME/)")
    run_parser.add_argument("--no-figures", action="store_true",
                            help="write the results only, no figures and summary")
    _add_set(run_parser)
    run_parser.add_argument("--quiet", action="store_true", help="no progress bar")

    variables_parser = commands.add_parser("variables", help="list an FMU's variables")
    variables_parser.add_argument("fmu", help="FMU name in fmu_sources/, .fmu file or source folder")

    validate_parser = commands.add_parser(
        "validate", help="check FMUs: FMPy's validation and a short standalone run")
    validate_parser.add_argument("fmus", nargs="*", help="FMUs to check (default: all in fmu_sources/)")

    export_parser = commands.add_parser("export-ssp", help="write a scenario as an SSP file")
    export_parser.add_argument("scenario", type=Path)
    export_parser.add_argument("output", type=Path, help="the .ssp file to write")
    _add_set(export_parser)

    identify_parser = commands.add_parser(
        "identify", help="make the drilling demonstration and identify its kinematic synergies")
    identify.add_arguments(identify_parser)

    study_parser = commands.add_parser(
        "study", help="run all studies of the paper's evaluation and write their report")
    study.add_arguments(study_parser)

    static_parser = commands.add_parser(
        "static-opt", help="static optimization of a run's motion: the activations with least sum(u^2)")
    static_parser.add_argument("results", type=Path, help="a run's result file (.csv or .parquet)")
    static_parser.add_argument("--out", type=Path, default=None,
                               help="folder of the CSV files (default: the result file's)")

    equilibrium_parser = commands.add_parser(
        "equilibrium", help="the initial posture and activations at which a scenario starts at rest")
    equilibrium_parser.add_argument("scenario", type=Path)
    _add_set(equilibrium_parser)

    report_parser = commands.add_parser("report", help="figures and summary from result files")
    report_parser.add_argument("results", type=Path, nargs="+", help="result files (.csv or .parquet)")
    report_parser.add_argument("--out", type=Path, default=None,
                               help="folder of the figures and summary (default: the first result's)")

    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING,
                        format="%(name)s: %(message)s")
    if args.command == "build":
        return build.main(args.names + (["--force"] if args.force else []))
    if args.command == "identify":
        return identify.identify_command(args)
    if args.command == "study":
        return study.study_command(args)
    if args.command == "static-opt":
        from master.paper import static_optimization  # MuJoCo and SciPy: only when the command runs
        return static_optimization.static_opt_command(args)
    if args.command == "equilibrium":
        from master.paper import equilibrium
        return equilibrium.equilibrium_command(args)
    if args.command == "report":
        from master.paper import report  # matplotlib and MuJoCo: only when the command runs
        return report.report_command(args)
    command = {"run": _run, "variables": _variables, "validate": _validate,
               "export-ssp": _export_ssp}[args.command]
    from master.fmu.instance import FmuError
    from master.fmu.interface import InterfaceError
    from master.cosim.results import ResultError
    from master.cosim.scenario import ScenarioError
    from master.cosim.ssp import SspError
    try:
        return command(args)
    except (ScenarioError, InterfaceError, ResultError, SspError) as error:
        print(f"exocosim {args.command}: {error}", file=sys.stderr)
        return EXIT_USAGE
    except FmuError as error:
        print(f"exocosim {args.command}: {error}", file=sys.stderr)
        return EXIT_FAILURE
    except BrokenPipeError:
        # The reader (e.g. `| head`) stopped reading: not an error of ours.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK


def _add_set(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="NAME=VALUE",
                        help="override a parameter (fmu.variable=value, value in YAML) or a "
                             "scenario key (stop=2, algorithm.name=jacobi); repeatable")


def _run(args: argparse.Namespace) -> int:
    from master.cosim import results, scenario, simulation

    loaded = scenario.load(args.scenario, args.overrides)
    out_dir = args.out if args.out is not None else Path("results") / args.scenario.stem
    output = out_dir / (loaded.output or f"{args.scenario.stem}.csv")
    results.check_writable(output)
    system = scenario.bind(loaded)
    bar = None if args.quiet or not sys.stderr.isatty() else _ProgressBar(loaded.start, loaded.stop)
    result = simulation.run(system, bar)
    if bar:
        bar.close()
    path = results.write(result, output)
    stats = result.statistics
    factor = stats.get("real_time_factor") or 0.0
    summary = (f"{stats['simulated_time']:.6g} s simulated in {stats['wall_time']:.3g} s "
               f"({factor:.3g}x real time), {stats['steps']} steps")
    if stats["rollbacks"]:
        summary += f", {stats['rollbacks']} rollbacks (at most {stats['iterations_max']} passes)"
    if stats["unconverged_steps"]:
        summary += f", {stats['unconverged_steps']} steps not converged"
    if system.bonds:
        summary += f", energy residual {stats['energy_residual']:.3g} J"
    if result.completed:
        print(f"{summary}; results: {path}")
        if not args.no_figures and "human" in system.interfaces:
            _figures(path)
        return EXIT_OK
    print(f"exocosim run: {result.message}", file=sys.stderr)
    print(f"{result.status}: {summary}; partial results: {path}")
    return EXIT_FAILURE


def _figures(result_file: Path) -> None:
    """The report's figures and summary for one run, beside its results (a run's figures are a
    by-product: if they cannot be made, say so and keep the results)."""
    from master.paper import report

    try:
        written = report.report([result_file], result_file.parent)
    except Exception as error:  # noqa: BLE001 - the run itself succeeded
        print(f"exocosim run: no figures: {error}", file=sys.stderr)
        return
    print(f"figures and summary: {', '.join(p.name for p in written)} in {result_file.parent}")


def _variables(args: argparse.Namespace) -> int:
    from master.fmu import interface
    from master.cosim import scenario

    iface = interface.read(scenario.fmu_file(args.fmu))
    print(f"{iface.model_name} ({iface.path}): {iface.model_description.description or ''}".rstrip())
    rows = [("name", "type", "causality", "variability", "unit", "start", "description")]
    for v in iface.variables.values():
        kind = v.type if not v.shape else f"{v.type}[{v.shape_text()}]"
        rows.append((v.name, kind, v.causality, v.variability, v.unit or "-",
                     _start_text(v), v.description))
    widths = [max(len(r[i]) for r in rows) for i in range(6)]
    for row in rows:
        print("  ".join(cell.ljust(w) for cell, w in zip(row, widths)) + "  " + row[6])
    return EXIT_OK


def _start_text(v) -> str:
    if v.start is None:
        return "-"
    values = [v.items[s - 1] if v.items and isinstance(s, int) and 0 < s <= len(v.items) else s
              for s in v.start]
    text = ", ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in values[:4])
    return text if len(values) == 1 else f"[{text}{', ...' if len(values) > 4 else ''}]"


def _validate(args: argparse.Namespace) -> int:
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    from master.cosim import scenario

    names = args.fmus or list(build.source_dirs())
    failed = 0
    for name in names:
        path = scenario.fmu_file(name)
        problems = validate_fmu(str(path))
        if not problems:
            try:
                rows = simulate_fmu(str(path), stop_time=0.01, output_interval=0.001,
                                    fmi_type="CoSimulation")
                detail = f"ok (modelDescription valid, {len(rows) - 1} steps standalone)"
            except Exception as error:  # FMPy raises plain exceptions for failing FMI calls
                problems = [f"standalone run failed: {error}"]
        if problems:
            failed += 1
            detail = "; ".join(problems)
        print(f"{name}: {detail}")
    return EXIT_FAILURE if failed else EXIT_OK


def _export_ssp(args: argparse.Namespace) -> int:
    from master.cosim import scenario, ssp

    system = scenario.bind(scenario.load(args.scenario, args.overrides))
    path = ssp.export(system, args.output)
    print(f"wrote {path}")
    return EXIT_OK


class _ProgressBar:
    """A one-line progress bar on stderr with the real-time factor."""

    def __init__(self, start: float, stop: float, width: int = 30):
        self.start, self.stop, self.width = start, stop, width
        self.began = time.perf_counter()

    def __call__(self, t: float) -> None:
        fraction = min(max((t - self.start) / (self.stop - self.start), 0.0), 1.0)
        filled = int(round(fraction * self.width))
        elapsed = time.perf_counter() - self.began
        factor = (t - self.start) / elapsed if elapsed > 0 else 0.0
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {fraction:6.1%} "
                         f"t = {t:.4g} s  {factor:.3g}x real time ")
        sys.stderr.flush()

    def close(self) -> None:
        sys.stderr.write("\n")


if __name__ == "__main__":
    sys.exit(main())
