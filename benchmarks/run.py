"""The performance table: each FMU alone, the paper scenario run by the master with its C loop and
with its Python loop and as the monolithic reference, the accuracy of the co-simulation against
the monolithic reference at sixteen times finer steps, and the cost against communication step,
internal step and simulated duration (docs/performance.md explains every column).

    python benchmarks/run.py [--runs 3] [--quick]
    python benchmarks/run.py --baseline COMMIT [--runs 5]   # this tree against COMMIT, alternately
    python benchmarks/run.py --baseline COMMIT --end-to-end  # only the command end to end

Every timed case runs in a fresh subprocess of its own (so its peak memory is its own and no case
warms another's caches); the table gives the median of ``--runs`` runs.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import fmus_alone  # noqa: E402
import master
from master.fmu import build  # noqa: E402
from master.cosim import scenario, simulation

SCENARIO = ROOT / "scenarios" / "drilling.yaml"
ACCURACY_RECORD = "record.variables=[human.q_H, human.hand_pose]"
TARGET_RTF, TARGET_OVERHEAD, TARGET_MASTER_SHARE = 20.0, 1.5, 0.25
HAND_BOUND_MM, JOINT_BOUND_DEG = 1.0, 0.5
TARGET_COMMAND_REST, TARGET_FIGURES = 1.5, 1.0   # s beyond the simulation; s of figures + summary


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
    """Time one case: ``fmu`` (one FMU alone through FMPy), ``alone`` (one FMU in the master's C
    loop) or ``cosim`` (the paper scenario; ``native``: the master's C loop, else its Python loop;
    ``algorithm``: monolithic for the reference); ``overrides`` (scenario) and ``parameters``
    (alone: by FMU name) add settings, e.g. the human's fitted paths."""
    if case["kind"] == "fmu":
        wall = fmus_alone.time_fmu(build.ensure_built([case["name"]])[case["name"]], case["step"],
                                   case["stop"])
        return {"wall": wall, "fmu": wall, "simulated": case["stop"],
                "steps": round(case["stop"] / case["step"]), "peak": _peak_mib()}
    if case["kind"] == "alone":
        return _alone_in_the_c_loop(case)
    overrides = [f"stop={case['stop']}", f"step={case['step']}", *_internal(case.get("internal")),
                 f"algorithm.native={'true' if case.get('native', True) else 'false'}",
                 f"algorithm.name={case.get('algorithm', 'gauss_seidel')}",
                 *case.get("overrides", [])]
    result = simulation.run(master.bind(scenario.load(SCENARIO, overrides)))
    if not result.completed:
        return {"failed": result.message}
    s = result.statistics
    return {"wall": s["wall_time"], "fmu": sum(s["fmu_time"].values()),
            "simulated": s["simulated_time"], "steps": s["steps"], "peak": _peak_mib()}


def _alone_in_the_c_loop(case: dict) -> dict:
    """One FMU as the only member of a scenario, stepped by the master's C loop: the time in its
    doStep without FMPy's per-call Python (what the FMU itself costs)."""
    fmu = build.ensure_built([case["name"]])[case["name"]]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "alone.yaml"
        path.write_text(yaml.safe_dump({"fmus": {case["name"]: str(fmu)}, "stop": case["stop"],
                                        "step": case["step"], "record": {"interval": case["stop"]},
                                        "parameters": case.get("parameters", {})}))
        result = simulation.run(master.bind(scenario.load(path)))
    if not result.completed:
        return {"failed": result.message}
    in_do_step = sum(result.statistics["fmu_time"].values())
    return {"wall": in_do_step, "fmu": in_do_step, "simulated": case["stop"],
            "steps": result.statistics["steps"], "peak": _peak_mib()}


def _tree_env(root: Path) -> dict:
    """The environment of a process that runs the tree at ``root`` (first on its path)."""
    return {**os.environ, "PYTHONPATH": str(root)}


def _sample(case: dict, root: Path = ROOT) -> dict:
    """One run of the case in a new process, with the benchmark and code of the tree at ``root``."""
    out = subprocess.run([sys.executable, str(root / "benchmarks" / "run.py"), "--case",
                          json.dumps(case)], capture_output=True, text=True, cwd=root,
                         env=_tree_env(root))
    if out.returncode != 0:
        return {"failed": (out.stderr.strip().splitlines() or ["no output"])[-1]}
    return json.loads(out.stdout.strip().splitlines()[-1])


def medians_of(cases: list[dict], runs: int) -> list[dict]:
    """Each case run ``runs`` times, the cases taking turns (so a change of the machine's load
    affects all of them alike); medians of wall and FMU time."""
    samples: list[list[dict]] = [[] for _ in cases]
    failures: dict[int, dict] = {}
    for _ in range(runs):
        for i, case in enumerate(cases):
            if i not in failures:
                sample = _sample(case)
                if "failed" in sample:
                    failures[i] = sample
                else:
                    samples[i].append(sample)
    keys = ("wall", "fmu", "peak")
    return [failures.get(i) or {**taken[0], **{k: statistics.median(s[k] for s in taken)
                                               for k in keys}}
            for i, taken in enumerate(samples)]


def median_of(case: dict, runs: int) -> dict:
    """The case run ``runs`` times, each in a new process; medians of wall and FMU time."""
    return medians_of([case], runs)[0]


# ---- accuracy (deterministic: one run each, untimed) -----------------------------------------

def _run(overrides: list[str]) -> simulation.results.Result:
    return simulation.run(master.bind(scenario.load(SCENARIO, [ACCURACY_RECORD, *overrides])))


def accuracy(cases: dict[str, list[str]], finest: float) -> dict:
    """Hand position (largest and RMS distance, mm) and joint angle (RMS, deg; all joints, worst
    joint) deviation of each case (scenario overrides) from the monolithic reference at the step
    ``finest`` (human and exoskeleton integrated as one system, one joint implicit step each)."""
    ref = _run(["algorithm.name=monolithic", f"step={finest}"])
    if not ref.completed:
        raise RuntimeError(f"the monolithic reference failed: {ref.message}")
    deviations = {}
    for label, overrides in cases.items():
        result = _run(overrides)
        if not result.completed:
            deviations[label] = result.message
            continue
        # Both record at the scenario's recording interval, so their rows are at the same times.
        np.testing.assert_allclose(result.frame["time"], ref.frame["time"], rtol=0, atol=1e-9)
        hand = 1e3 * np.linalg.norm(result.vector("human.hand_pose")[:, :3]
                                    - ref.vector("human.hand_pose")[:, :3], axis=1)
        joints = np.degrees(result.vector("human.q_H") - ref.vector("human.q_H"))
        deviations[label] = (hand.max(), np.sqrt(np.mean(hand ** 2)), np.sqrt(np.mean(joints ** 2)),
                             np.sqrt(np.mean(joints ** 2, axis=0)).max())
    return deviations


# ---- the main job end to end: the command as a user types it --------------------------------------

def _command(extra: list[str], root: Path = ROOT) -> dict:
    """Wall time of one ``exocosim run scenarios/drilling.yaml`` in a new Python process (its
    start included), and the simulation's own wall time as the command reports it. Python keeps
    the compiled modules as an installed package has them (PYTHONDONTWRITEBYTECODE would compile
    every module at every start)."""
    env = {k: v for k, v in _tree_env(root).items() if k != "PYTHONDONTWRITEBYTECODE"}
    scenario_file = root / SCENARIO.relative_to(ROOT)
    with tempfile.TemporaryDirectory() as out:
        began, cpu = time.perf_counter(), _children_cpu()
        done = subprocess.run([sys.executable, "-m", "master.cli", "run", str(scenario_file),
                               "--out", out, "--quiet", *extra], capture_output=True, text=True,
                              cwd=root, env=env)
        wall, cpu = time.perf_counter() - began, _children_cpu() - cpu
    if done.returncode != 0:
        return {"failed": (done.stderr.strip().splitlines() or ["no output"])[-1]}
    return {"wall": wall, "cpu": cpu,
            "sim": float(re.search(r"simulated in ([0-9.e+-]+) s", done.stdout)[1])}


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _met(value: float, bound: float) -> str:
    return f"{value:.2f} s (target <= {bound:g} s: {'met' if value <= bound else 'NOT met'})"


def end_to_end(runs: int) -> str:
    """The command with and without its figures, taking turns after one run of each to warm the
    caches; medians. The figures' and the summary's cost is the difference of the two. The CPU
    time (user + system, the figures' processes included) tells what the wall time would be on an
    idle machine."""
    samples: dict[str, list[dict]] = {"figures": [], "results only": []}
    for turn in range(runs + 1):
        for label, extra in (("figures", []), ("results only", ["--no-figures"])):
            sample = _command(extra)
            if "failed" in sample:
                return f"exocosim run {SCENARIO.name}: failed: {sample['failed']}"
            if turn:
                samples[label].append(sample)
    wall = {k: statistics.median(s["wall"] for s in v) for k, v in samples.items()}
    cpu = {k: statistics.median(s["cpu"] for s in v) for k, v in samples.items()}
    sim = statistics.median(s["sim"] for s in samples["figures"])
    return (f"exocosim run {SCENARIO.name}, Python start included, median of {runs}: "
            f"{wall['figures']:.2f} s wall ({cpu['figures']:.2f} s CPU), simulation {sim:.2f} s\n"
            f"  the command beyond the simulation: {_met(wall['figures'] - sim, TARGET_COMMAND_REST)}\n"
            f"  figures and summary: {_met(wall['figures'] - wall['results only'], TARGET_FIGURES)}"
            f" wall, {cpu['figures'] - cpu['results only']:.2f} s CPU\n"
            f"  --no-figures: {wall['results only']:.2f} s wall ({cpu['results only']:.2f} s CPU)")


# ---- this tree against a baseline commit ----------------------------------------------------------

def against_baseline(commit: str, runs: int, command_only: bool = False) -> str:
    """The paper scenario's simulation (C loop, Python loop and the monolithic reference in the
    Python loop, each in its own process), the main job's command end to end and the human FMU
    alone (its time in doStep for 2 s in the master's C loop), of this tree and of ``commit``
    (checked out into a temporary worktree), taking turns after one warm-up run of each; medians
    and their ratios (this tree / baseline), and the ratio of each turn's pair. ``command_only``:
    the command end to end alone."""
    paper = scenario.load(SCENARIO)
    cosim = {"kind": "cosim", "step": paper.step, "stop": paper.stop}
    measures = {"simulation, C loop": lambda root: _sample(cosim, root),
                "simulation, Python loop": lambda root: _sample({**cosim, "native": False}, root),
                "monolithic, Python loop": lambda root: _sample(
                    {**cosim, "native": False, "algorithm": "monolithic"}, root),
                "exocosim run, end to end": lambda root: _command([], root),
                "human FMU alone, 2 s": lambda root: _sample(
                    {"kind": "alone", "name": "human", "step": paper.step, "stop": 2.0}, root)}
    if command_only:
        measures = {label: measures[label] for label in ("exocosim run, end to end",)}
    with tempfile.TemporaryDirectory() as folder:
        tree = Path(folder) / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), commit],
                       check=True, capture_output=True)
        try:
            trees = {"this tree": ROOT, commit: tree}
            samples = {(m, t): [] for m in measures for t in trees}
            for turn in range(runs + 1):
                for label, measure in measures.items():
                    for name, root in trees.items():
                        value = measure(root)
                        if "failed" in value:
                            return f"{label} failed in {name}: {value['failed']}"
                        if turn:
                            samples[label, name].append(value)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                           capture_output=True)
    lines = [f"this tree against {commit}, {SCENARIO.name}, median of {runs} alternate runs (wall s; "
             "the command's CPU s, its processes' user + system, beside it)"]
    for label in measures:
        for kind in ("wall", "cpu"):
            if kind not in samples[label, "this tree"][0]:
                continue
            this, base = (statistics.median(s[kind] for s in samples[label, name]) for name in trees)
            pairs = sorted(t[kind] / b[kind] for t, b in zip(*(samples[label, name] for name in trees)))
            lines.append(f"  {label + (', CPU' if kind == 'cpu' else ''):<26} this {this:7.3f}  "
                         f"baseline {base:7.3f}  ratio {this / base:5.3f}  "
                         f"(turn by turn, sorted: {' '.join(f'{r:.3f}' for r in pairs)})")
    return "\n".join(lines)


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
    parser.add_argument("--end-to-end", action="store_true",
                        help="only the main job's command end to end (with --baseline: only its "
                             "row)")
    parser.add_argument("--baseline", metavar="COMMIT",
                        help="only this tree against COMMIT: the paper scenario, the main job and "
                             "the human FMU alone")
    parser.add_argument("--case", help=argparse.SUPPRESS)  # one case, in a subprocess
    args = parser.parse_args(argv)
    if args.case:
        print(json.dumps(measure(json.loads(args.case))))
        return 0
    build.ensure_built(None)
    if args.baseline:
        print(fmus_alone.machine())
        print(against_baseline(args.baseline, args.runs, args.end_to_end))
        return 0
    if args.end_to_end:
        print(fmus_alone.machine())
        print(end_to_end(args.runs))
        return 0
    base = scenario.load(SCENARIO)
    h, stop = base.step, (2.0 if args.quick else base.stop)
    print(fmus_alone.machine())
    print(f"scenario {SCENARIO.name}: {stop:g} s simulated, communication step {h * 1e3:g} ms; "
          f"median of {args.runs} runs, each in its own process")
    print("RTF = simulated s per wall s; FMU = share of wall time in doStep; master = the rest "
          "(the master's own work incl. loading and initializing the FMUs)\n")
    print(HEADER)
    for name in ("human", "exoskeleton", "coupling", "process"):
        goal = fmus_alone.TARGETS.get(name, fmus_alone.DEFAULT_TARGET)
        m = median_of({"kind": "fmu", "name": name, "step": h, "stop": 2.0}, args.runs)
        print(_row(f"{name} alone (FMPy)", m, f">= {goal:g}x"))
        m = median_of({"kind": "alone", "name": name, "step": h, "stop": 2.0}, args.runs)
        print(_row(f"{name} alone (C loop)", m, f">= {goal:g}x"))
    native, python, mono = medians_of(
        [{"kind": "cosim", "step": h, "stop": stop},
         {"kind": "cosim", "step": h, "stop": stop, "native": False},
         {"kind": "cosim", "step": h, "stop": stop, "algorithm": "monolithic"}], args.runs)
    print(_row("scenario, master C loop", native,
               f"RTF >= {TARGET_RTF:g}, master <= {100 * TARGET_MASTER_SHARE:g}%"))
    print(_row("scenario, master Python loop", python, "algorithm.native: false"))
    print(_row("monolithic reference", mono, "algorithm.name: monolithic, same step"))
    for label, m in (("C loop", native), ("Python loop", python)):
        if "failed" not in m:
            print(f"{label}: wall / time in doStep = {m['wall'] / m['fmu']:.2f}", end="")
            if "failed" not in mono:
                print(f", wall / monolithic wall = {m['wall'] / mono['wall']:.2f}", end="")
            print(f" (target <= {TARGET_OVERHEAD:g})")
    print(end_to_end(args.runs))

    steps = [1e-3, 5e-4] if args.quick else [2e-3, 1e-3, 5e-4, 2.5e-4]
    finest = 1.25e-4 if args.quick else 6.25e-5
    cases = {f"co-sim step {h * 1e3:g} ms": [f"step={h}"] for h in steps}
    cases["co-sim step 1 ms, exoskeleton internal 1 ms"] = ["exoskeleton.internal_step=0.001"]
    cases[f"co-sim step {finest * 2e3:g} ms, exoskeleton {finest * 1e3:g}"] = [
        f"step={2 * finest}", f"exoskeleton.internal_step={finest}"]
    for mono_step in ([1e-3, 2.5e-4] if args.quick else [1e-3, 5e-4, 2.5e-4, 1.25e-4]):
        cases[f"monolithic step {mono_step * 1e3:g} ms"] = ["algorithm.name=monolithic",
                                                             f"step={mono_step}"]
    print(f"\naccuracy (co-sim internal steps: the scenario's, at most the communication step): "
          f"deviation from the monolithic reference at a step of {finest * 1e3:g} ms over the "
          "whole scenario")
    print(f"{'case':<42} {'hand max mm':>11} {'hand RMS mm':>11} {'q RMS deg':>9} "
          f"{'worst joint':>11}")
    for label, d in accuracy(cases, finest).items():
        print(f"{label:<42} failed: {d}" if isinstance(d, str) else
              f"{label:<42} {d[0]:11.3f} {d[1]:11.3f} {d[2]:9.3f} {d[3]:11.3f}")
    print(f"(bounds: hand < {HAND_BOUND_MM:g} mm, joints < {JOINT_BOUND_DEG:g} deg RMS)")

    print("\ncost against the communication step (internal steps: the scenario's, at most the "
          "communication step)")
    print(HEADER)
    for step in steps:
        case = {"kind": "cosim", "step": step, "stop": stop}
        print(_row(f"communication {step * 1e3:g} ms", median_of(case, args.runs)))

    print("\ncost against the internal step (human and exoskeleton; communication step = internal)")
    print(HEADER)
    for internal in ([1e-3, 5e-4] if args.quick else [1e-3, 5e-4, 2.5e-4]):
        case = {"kind": "cosim", "step": internal, "internal": internal, "stop": stop}
        print(_row(f"internal {internal * 1e3:g} ms", median_of(case, args.runs)))

    print("\ncost against the simulated duration (should be linear: constant RTF)")
    print(HEADER)
    for duration in ([1.0, 2.0] if args.quick else [2.5, 5.0, 10.0, 20.0]):
        print(_row(f"{duration:g} s simulated", median_of({"kind": "cosim", "step": h,
                                                            "stop": duration}, args.runs)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
