"""Speed of each FMU alone: real-time factor at its default internal step and a communication step.

    python benchmarks/fmus_alone.py [--step 0.001] [--duration 2] [--runs 5] [NAME ...]

Each FMU is stepped with FMPy's FMU2Slave, inputs left at their start values, for `duration` simulated
seconds; the table gives the median of `runs` runs, the time per doStep call and the process's peak
memory after loading. Targets: human >= 30x real time, the others >= 200x.
"""

from __future__ import annotations

import argparse
import platform
import resource
import shutil
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from master.fmu import build  # noqa: E402

TARGETS = {"human": 30.0}
DEFAULT_TARGET = 200.0


def machine() -> str:
    """One line about this machine: processor, cores, Python and the pinned libraries."""
    cpu = "unknown processor"
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    import fmpy
    import mujoco
    import os
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"mujoco {mujoco.__version__}, fmpy {fmpy.__version__}")


def time_fmu(path: Path, step: float, duration: float) -> float:
    """Wall seconds to simulate `duration` seconds of one fresh instance."""
    description = read_model_description(str(path))
    directory = extract(str(path))
    try:
        slave = FMU2Slave(guid=description.guid, unzipDirectory=directory,
                          modelIdentifier=description.coSimulation.modelIdentifier,
                          instanceName="bench")
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        n = int(round(duration / step))
        start = time.perf_counter()
        t = 0.0
        for k in range(n):
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            t = (k + 1) * step
        elapsed = time.perf_counter() - start
        slave.terminate()
        slave.freeInstance()
        return elapsed
    finally:
        shutil.rmtree(directory, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="FMUs (default: all)")
    parser.add_argument("--step", type=float, default=0.001, help="communication step [s]")
    parser.add_argument("--duration", type=float, default=2.0, help="simulated time per run [s]")
    parser.add_argument("--runs", type=int, default=5, help="runs per FMU (median reported)")
    args = parser.parse_args(argv)
    fmus = build.ensure_built(args.names or None)
    print(machine())
    print(f"communication step {args.step * 1e3:g} ms, {args.duration:g} s simulated, "
          f"median of {args.runs} runs")
    print(f"{'FMU':<12} {'RTF':>9} {'target':>7} {'us/doStep':>10} {'proc MiB':>9}  verdict")
    for name, path in fmus.items():
        times = [time_fmu(path, args.step, args.duration) for _ in range(args.runs)]
        wall = statistics.median(times)
        rtf = args.duration / wall
        target = TARGETS.get(name, DEFAULT_TARGET)
        per_call = wall / (args.duration / args.step) * 1e6
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        verdict = "meets" if rtf >= target else "BELOW"
        print(f"{name:<12} {rtf:9.1f} {target:7.0f} {per_call:10.2f} {peak:9.1f}  {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
