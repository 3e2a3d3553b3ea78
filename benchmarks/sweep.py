"""Sweep throughput, per-sample overhead and the client's memory over a long sweep.

    python benchmarks/sweep.py [--samples 8] [--stop 10] [--memory-samples 1000] [--skip-memory]

1. Throughput: the same sweep of paper-scenario samples (scenarios/drilling.yaml, `--stop` s each,
   the coupling damping varied) on a local cluster of 1 and of 2 worker processes; samples per
   second from the first submission to the last row. Target: 2 workers >= 1.8 x 1 worker.
2. Overhead per sample: each worker's time per sample (run time x workers / samples) minus the
   simulation's own wall time (the engine's, which includes instantiating and initializing the
   FMUs), relative to that wall time. It covers scheduling, transfer, binding, metrics and the
   result's return. Target: <= 10 %.
3. Memory: the client process's resident memory during a sweep of `--memory-samples` 1 s runs of the
   coupling-stiffness scenario, sampled every 0.2 s: at the start of the run phase, after each
   quarter of it, at its end, and its peak.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
from pathlib import Path

import pandas as pd
import psutil
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from master.sweep import runner  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def write_sweep(folder: Path, data: dict) -> Path:
    path = folder / "sweep.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def throughput(folder: Path, samples: int, stop: float, workers: int
               ) -> tuple[float, float, float, float]:
    """(samples per second, mean simulation wall time, overhead per sample, the part of it spent
    on the worker outside the simulation) of one sweep [s]."""
    path = write_sweep(folder, {
        "scenario": str(REPO / "scenarios" / "drilling.yaml"), "set": {"stop": stop},
        "factors": {"coupling.d_t": {"values": [[d, d, d] for d in range(40, 40 + samples)]}},
        "metrics": ["effort", "joint_rmse", "peak_offset", "wall_time"]})
    out = folder / f"out-{workers}"
    outcome = runner.run(runner.plan(path), out, workers=workers, progress=False)
    rows = pd.read_parquet(out / "samples.parquet")
    assert (rows["status"] == "ok").all(), rows["message"].tolist()
    wall = float(rows["wall_time"].mean())
    per_sample = outcome.run_time * workers / samples
    on_worker = float((rows["sample_time"] - rows["wall_time"]).mean())
    return samples / outcome.run_time, wall, per_sample - wall, on_worker


def memory(folder: Path, samples: int) -> dict[str, float]:
    """Client RSS [MB] at the start of the run phase, its peak and at its end."""
    path = write_sweep(folder, {
        "scenario": str(REPO / "scenarios" / "coupling_stiffness.yaml"), "set": {"stop": 1.0},
        "factors": {"stiffness": {"geomspace": [0.1, 100, samples],
                                  "scales": ["coupling.k_t", "coupling.k_r"]}},
        "metrics": ["peak_offset", "peak_force", "wall_time"]})
    process = psutil.Process()
    trace: list[tuple[float, float]] = []
    done = threading.Event()

    def watch() -> None:
        while not done.is_set():
            trace.append((time.perf_counter(), process.memory_info().rss / 2 ** 20))
            time.sleep(0.2)

    the_plan = runner.plan(path)
    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    began = time.perf_counter()
    outcome = runner.run(the_plan, folder / "out-memory", progress=False)
    done.set()
    watcher.join()
    run_start = began + (outcome.elapsed - outcome.run_time)   # after the cluster started
    during = [rss for t, rss in trace if t >= run_start]
    quarters = [during[min(len(during) - 1, len(during) * q // 4)] for q in (1, 2, 3)]
    return {"start": during[0], "quarters": quarters, "peak": max(during), "end": during[-1],
            "samples": outcome.done, "failed": outcome.failed, "seconds": outcome.run_time}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=8)
    parser.add_argument("--stop", type=float, default=10.0)
    parser.add_argument("--memory-samples", type=int, default=1000)
    parser.add_argument("--skip-memory", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="exocosim-sweep-bench-") as tmp:
        folder = Path(tmp)
        print(f"drilling.yaml, stop = {args.stop:g} s, {args.samples} samples per sweep")
        rates = {}
        for workers in (1, 2):
            rate, wall, overhead, on_worker = throughput(folder, args.samples, args.stop, workers)
            rates[workers] = rate
            label = f"{workers} worker{'s' if workers > 1 else ' '}"
            print(f"  {label}: {rate:.3f} samples/s; simulation {wall:.3f} s per sample, "
                  f"overhead {overhead * 1e3:.0f} ms ({100 * overhead / wall:.1f} %; "
                  f"{on_worker * 1e3:.0f} ms of it on the worker outside the simulation)")
        print(f"  throughput 2 workers / 1 worker: {rates[2] / rates[1]:.2f} x (target >= 1.8)")
        if not args.skip_memory:
            m = memory(folder, args.memory_samples)
            print(f"coupling_stiffness.yaml, stop = 1 s: {m['samples']} samples "
                  f"({m['failed']} failed) in {m['seconds']:.1f} s; client memory "
                  f"{m['start']:.0f} MB at the start of the run, "
                  f"{' / '.join(f'{q:.0f}' for q in m['quarters'])} MB after 1/4, 1/2, 3/4 of it, "
                  f"{m['end']:.0f} MB at the end, peak {m['peak']:.0f} MB")


if __name__ == "__main__":
    main()
