"""``exocosim export-ssp``: a scenario as an SSP file, for other FMI masters."""

from __future__ import annotations

import argparse
from pathlib import Path

import master
from master.commands.run import add_overrides
from master.cosim import results, ssp
from master.errors import EXIT_OK


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", type=Path)
    parser.add_argument("output", type=Path, help="the .ssp file to write")
    add_overrides(parser)


def command(args: argparse.Namespace) -> int:
    results.check_folder(args.output.parent)
    system = master.bind(master.load_scenario(args.scenario, args.overrides))
    print(f"wrote {ssp.export(system, args.output)}")
    return EXIT_OK
