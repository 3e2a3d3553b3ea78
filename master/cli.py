"""The ``exocosim`` command line."""

from __future__ import annotations

import argparse
import sys

from master import build


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``exocosim`` console script; returns the exit code."""
    parser = argparse.ArgumentParser(prog="exocosim", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    build_parser = commands.add_parser("build", help="build the FMUs that are missing or stale")
    build_parser.add_argument("names", nargs="*", help="FMUs to build (default: all)")
    build_parser.add_argument("--force", action="store_true", help="rebuild even if up to date")
    args = parser.parse_args(argv)
    if args.command == "build":
        return build.main(args.names + (["--force"] if args.force else []))
    return 2


if __name__ == "__main__":
    sys.exit(main())
