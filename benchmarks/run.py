"""The performance table: each FMU alone, the paper scenario co-simulated and by the C reference loop,
the cost against communication step, internal step and simulated duration, and the accuracy of the
co-simulation against the reference (docs/performance.md explains every column).

    python benchmarks/run.py [--runs 3] [--quick]

Every timed case runs in a fresh subprocess of its own (so its peak memory is its own and no case
warms another's caches); the table gives the median of ``--runs`` runs.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import fmus_alone  # noqa: E402
import reference  # noqa: E402
from master import build, scenario, simulation  # noqa: E402

SCENARIO = ROOT / "scenarios" / "drilling.yaml"
ACCURACY_RECORD = "record.variables=[human.q_H, human.hand_pose]"
TARGET_RTF, TARGET_REFERENCE_RATIO, TARGET_MASTER_SHARE = 20.0, 1.5, 0.25
HAND_BOUND_MM, JOINT_BOUND_DEG = 1.0, 0.5


# ---- one case, measured inside its own subprocess ---------------------------------------------

def _peak_mib() -> float:
    """This process's peak resident memory (VmHWM: unlike ru_maxrss, not inherited across exec)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _internal(step: float | None) -> list[str]:
    return [] if step is None else [f"human.internal_step={step}", f"exoskeleton.internal_step={step}"]


def measure(case: dict) -> dict:
    """Time one case: ``fmu`` (one FMU alone), ``cosim`` (the master) or ``reference`` (the C loop)."""
    if case["kind"] == "fmu":
        wall = fmus_alone.time_fmu(build.ensure_built([case["name"]])[case["name"]], case["step"],
                                   case["stop"])
        return {"wall": wall, "fmu": wall, "simulated": case["stop"],
                "steps": round(case["stop"] / case["step"]), "peak": _peak_mib()}
    overrides = [f"stop={case['stop']}", f"step={case['step']}", *_internal(case.get("internal"))]
    system = scenario.bind(scenario.load(SCENARIO, overrides))
    if case["kind"] == "reference":
        ref = reference.run(system, case["step"])
        return {"wall": ref.wall_time, "fmu": sum(ref.fmu_time.values()), "simulated": case["stop"],
                "steps": ref.steps, "peak": _peak_mib()}
    result = simulation.run(system)
    if not result.completed:
        return {"failed": result.message}
    s = result.statistics
    return {"wall": s["wall_time"], "fmu": sum(s["fmu_time"].values()),
            "simulated": s["simulated_time"], "steps": s["steps"], "peak": _peak_mib()}


def median_of(case: dict, runs: int) -> dict:
    """The case run ``runs`` times, each in a new process; medians of wall and FMU time."""
    samples = []
    for _ in range(runs):
        out = subprocess.run([sys.executable, __file__, "--case", json.dumps(case)],
                             capture_output=True, text=True, cwd=ROOT)
        if out.returncode != 0:
            return {"failed": (out.stderr.strip().splitlines() or ["no output"])[-1]}
        sample = json.loads(out.stdout.strip().splitlines()[-1])
        if "failed" in sample:
            return sample
        samples.append(sample)
    keys = ("wall", "fmu", "peak")
    return {**samples[0], **{k: statistics.median(s[k] for s in samples) for k in keys}}


# ---- accuracy (deterministic: one run each, untimed) -----------------------------------------

def accuracy(steps: list[float], reference_step: float) -> tuple[dict, str]:
    """Hand position (max, mm) and joint angle (RMS, deg) deviation of the co-simulation at each
    communication step from the C reference loop at ``reference_step``."""
    ref = reference.run(scenario.bind(scenario.load(SCENARIO, [ACCURACY_RECORD])), reference_step)
    deviations = {}
    for h in steps:
        result = simulation.run(scenario.bind(scenario.load(SCENARIO, [ACCURACY_RECORD, f"step={h}"])))
        if not result.completed:
            deviations[h] = None
            continue
        hand = result.vector("human.hand_pose")[:, :3] - ref.vector("human.hand_pose")[:, :3]
        joints = result.vector("human.q_H") - ref.vector("human.q_H")
        deviations[h] = (1e3 * np.linalg.norm(hand, axis=1).max(),
                         np.degrees(np.sqrt(np.mean(joints ** 2))),
                         np.degrees(np.sqrt(np.mean(joints ** 2, axis=0))).max())
    return deviations, f"C reference loop at {reference_step * 1e3:g} ms"


# ---- the table ---------------------------------------------------------------------------------

def _row(label: str, m: dict, target: str = "") -> str:
    if "failed" in m:
        return f"{label:<34} failed: {m['failed']}"
    rtf = m["simulated"] / m["wall"]
    fmu_share = m["fmu"] / m["wall"]
    return (f"{label:<34} {rtf:8.1f} {m['wall']:8.3f} {100 * fmu_share:6.0f}% "
            f"{100 * (1 - fmu_share):6.0f}% {m['steps'] / m['wall']:9.0f} {m['peak']:8.0f}  {target}")


HEADER = (f"{'case':<34} {'RTF':>8} {'wall s':>8} {'FMU':>7} {'master':>7} {'steps/s':>9} "
          f"{'peak MiB':>8}  target")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="runs per case (median reported)")
    parser.add_argument("--quick", action="store_true", help="shorter runs, fewer sweep points")
    parser.add_argument("--case", help=argparse.SUPPRESS)  # one case, in a subprocess
    args = parser.parse_args(argv)
    if args.case:
        print(json.dumps(measure(json.loads(args.case))))
        return 0
    build.ensure_built(None)
    base = scenario.load(SCENARIO)
    h, stop = base.step, (2.0 if args.quick else base.stop)
    print(fmus_alone.machine())
    print(f"scenario {SCENARIO.name}: {stop:g} s simulated, communication step {h * 1e3:g} ms; "
          f"median of {args.runs} runs, each in its own process")
    print("RTF = simulated s per wall s; FMU = share of wall time in doStep (for the master's runs "
          "the rest, master, is its own Python incl. loading and initialization)\n")
    print(HEADER)
    for name in ("human", "exoskeleton", "coupling", "process"):
        m = median_of({"kind": "fmu", "name": name, "step": h, "stop": 2.0}, args.runs)
        goal = fmus_alone.TARGETS.get(name, fmus_alone.DEFAULT_TARGET)
        print(_row(f"{name} alone", m, f">= {goal:g}x"))
    cosim = median_of({"kind": "cosim", "step": h, "stop": stop}, args.runs)
    ref = median_of({"kind": "reference", "step": h, "stop": stop}, args.runs)
    print(_row("scenario, master (gauss_seidel)", cosim,
               f"RTF >= {TARGET_RTF:g}, master <= {100 * TARGET_MASTER_SHARE:g}%"))
    print(_row("scenario, C reference loop", ref, "the limit"))
    if "failed" not in cosim and "failed" not in ref:
        print(f"co-simulation wall / reference wall = {cosim['wall'] / ref['wall']:.2f} "
              f"(target <= {TARGET_REFERENCE_RATIO:g})")

    sweep = [1e-3, 2e-3, 5e-3] if args.quick else [1e-3, 2e-3, 4e-3, 5e-3, 1e-2]
    print("\ncost and accuracy against the communication step (internal steps 1 ms); deviation "
          "from the C reference loop at 1 ms over the full scenario")
    deviations, _ = accuracy(sweep, h)
    print(HEADER + f"  {'hand max mm':>11} {'q RMS deg':>9} {'worst joint':>11}")
    for step in sweep:
        m = median_of({"kind": "cosim", "step": step, "stop": stop}, args.runs)
        d = deviations[step]
        dev = "  diverged" if d is None else f"  {d[0]:11.3f} {d[1]:9.3f} {d[2]:11.3f}"
        print(_row(f"step {step * 1e3:g} ms", m) + dev)
    print(f"(bounds: hand < {HAND_BOUND_MM:g} mm, joints < {JOINT_BOUND_DEG:g} deg RMS)")

    print("\ncost against the internal step (human and exoskeleton; communication step = internal)")
    print(HEADER)
    for internal in ([1e-3, 5e-4] if args.quick else [2e-3, 1e-3, 5e-4]):
        case = {"step": internal, "internal": internal, "stop": stop}
        print(_row(f"internal {internal * 1e3:g} ms, master", median_of({"kind": "cosim", **case},
                                                                       args.runs)))
        print(_row(f"internal {internal * 1e3:g} ms, C loop", median_of({"kind": "reference", **case},
                                                                       args.runs)))

    print("\ncost against the simulated duration (should be linear: constant RTF)")
    print(HEADER)
    for duration in ([1.0, 2.0] if args.quick else [2.5, 5.0, 10.0]):
        print(_row(f"{duration:g} s simulated", median_of({"kind": "cosim", "step": h,
                                                            "stop": duration}, args.runs)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
