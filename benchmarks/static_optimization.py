"""The static optimum of the drilling run, the part of its figures that solves the most: CPU and wall
time of ``static_optimization.from_result`` on the run's recorded motion, the fastest of ``--runs``
(the machine's other work only ever adds time).

    python -m benchmarks.static_optimization [--runs 7] [--stop 10]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import master
from master.fmu import build
from master.paper import static_optimization

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "drilling.yaml"


def timed(result, runs: int) -> tuple[float, float, int]:
    """The fastest CPU and wall time [s] of the static optimum of result over runs, and its samples."""
    cpu, wall = [], []
    for _ in range(runs):
        began_cpu, began_wall = time.process_time(), time.perf_counter()
        optimum = static_optimization.from_result(result)
        cpu.append(time.process_time() - began_cpu)
        wall.append(time.perf_counter() - began_wall)
    return min(cpu), min(wall), optimum.time.size


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="timed repetitions (the fastest reported)")
    parser.add_argument("--stop", type=float, default=None,
                        help="simulated duration [s] (default: the scenario's)")
    args = parser.parse_args(argv)
    build.ensure_built(None)
    result = master.run_file(SCENARIO, [] if args.stop is None else [f"stop={args.stop}"])
    cpu, wall, samples = timed(result, args.runs)
    print(f"static optimum of {SCENARIO.name}, {samples} samples, fastest of {args.runs}: "
          f"{cpu:.3f} s CPU ({1e3 * cpu / samples:.3f} ms per sample), {wall:.3f} s wall")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
