"""The reference run: the scenario's FMUs stepped by a loop in C at their internal step, no Python.

What it is, exactly: the same four FMU binaries (fmus/*.fmu), loaded, parameterized and initialized by
the master's own code (master.simulation), then advanced by reference_loop.c, which repeats the FMI
calls of the master's Gauss-Seidel step (the same reads, sends and doSteps in the same order) at a
communication step equal to the FMUs' internal step (1 ms: the coupling is evaluated at every
internal step), interpolates the input tables and records the outputs itself. It is *not* a single
MuJoCo model of human and exoskeleton: the two stay separate MuJoCo simulations joined by the
coupling FMU, each integrating the coupling's stiffness implicitly inside its own step. So it serves
as

- the limit of the co-simulation's cost: what stepping these FMUs costs with no master overhead and
  no coarser exchange than the models' own discretization;
- the accuracy reference: the co-simulation at a coarser communication step is compared with it.

    python benchmarks/reference.py [SCENARIO] [--step H] [--stop T]
"""

from __future__ import annotations

import argparse
import ctypes
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from master import scenario, simulation  # noqa: E402
from master.instance import Instance, MessageLog, RealPort  # noqa: E402

SOURCE = Path(__file__).with_name("reference_loop.c")
LIBRARY = ROOT / "build" / "benchmarks" / "reference_loop.so"
DEFAULT_SCENARIO = ROOT / "scenarios" / "drilling.yaml"


# The structures of reference_loop.c.
class _Port(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("get", ctypes.c_void_p), ("set", ctypes.c_void_p),
                ("vrs", ctypes.c_void_p), ("n", ctypes.c_size_t), ("buffer", ctypes.c_void_p)]


class _Fmu(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("do_step", ctypes.c_void_p)]


class _Operation(ctypes.Structure):
    _fields_ = [("code", ctypes.c_int), ("index", ctypes.c_int)]


class _Table(ctypes.Structure):
    _fields_ = [("times", ctypes.c_void_p), ("values", ctypes.c_void_p), ("rows", ctypes.c_int),
                ("width", ctypes.c_int), ("hold", ctypes.c_int), ("target", ctypes.c_void_p),
                ("cursor", ctypes.c_int)]


class _Loop(ctypes.Structure):
    _fields_ = [("fmus", ctypes.c_void_p), ("ports", ctypes.c_void_p),
                ("schedule", ctypes.c_void_p), ("schedule_length", ctypes.c_int),
                ("tables", ctypes.c_void_p), ("table_count", ctypes.c_int),
                ("record_ports", ctypes.c_void_p), ("record_count", ctypes.c_int),
                ("rows", ctypes.c_void_p), ("row_width", ctypes.c_int),
                ("fmu_seconds", ctypes.c_void_p)]


_CODES = {"get": 0, "set": 1}
_OP_STEP = 2


def library() -> ctypes.CDLL:
    """reference_loop.c compiled (again when the source is newer) with the system's C compiler."""
    if not LIBRARY.exists() or LIBRARY.stat().st_mtime < SOURCE.stat().st_mtime:
        import fmpy
        headers = Path(fmpy.__file__).parent / "c-code"
        LIBRARY.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run([os.environ.get("CC", "cc"), "-std=c11", "-O2", "-fPIC", "-shared",
                        "-D_POSIX_C_SOURCE=199309L", f"-I{headers}", str(SOURCE), "-o",
                        str(LIBRARY)], check=True)
    lib = ctypes.CDLL(str(LIBRARY))
    lib.reference_run.argtypes = [ctypes.POINTER(_Loop), ctypes.c_double, ctypes.c_double,
                                  ctypes.c_int, ctypes.c_int]
    lib.reference_run.restype = ctypes.c_int
    return lib


@dataclass
class Reference:
    """A reference run's recorded rows and what it cost."""

    columns: list[str]
    data: np.ndarray               # rows x columns, the first column time
    wall_time: float               # s, the C loop alone
    setup_time: float              # s, loading and initializing the FMUs (the master's code)
    fmu_time: dict[str, float]     # s in doStep, per FMU
    steps: int

    def vector(self, name: str) -> np.ndarray:
        """The columns of one recorded variable, e.g. ``human.q_H``."""
        picked = [i for i, c in enumerate(self.columns) if c == name or c.startswith(name + "[")]
        return self.data[:, picked]


def run(system: scenario.System, step: float | None = None) -> Reference:
    """Run a bound Gauss-Seidel scenario with the C loop at ``step`` (default: the scenario's)."""
    s = system.scenario
    h = step or s.step
    interval = s.record.interval or h
    record_every = max(1, round(interval / h))
    if not math.isclose(record_every * h, interval, rel_tol=1e-9):
        raise ValueError(f"the recording interval {interval} s is not a multiple of the step {h} s")
    steps = int(math.ceil((s.stop - s.start) / h - 1e-9))
    started = time.perf_counter()
    messages = MessageLog()
    instances: dict[str, Instance] = {}
    try:
        simulation.instantiate(system, messages, instances)
        network = simulation.Network(system, instances)
        simulation.initialize(system, network)
        setup = time.perf_counter() - started
        loop, keep, columns, seconds = _loop(system, network, steps // record_every + 1)
        begin = time.perf_counter()
        done = library().reference_run(ctypes.byref(loop), s.start, h, steps, record_every)
        wall = time.perf_counter() - begin
        if done < steps:
            failing = messages.last_error
            raise RuntimeError(f"the reference run failed at t = {s.start + done * h:.9g} s: "
                               f"{failing}")
        rows = keep["rows"]
    finally:
        for instance in instances.values():
            instance.close()
    return Reference(columns, rows, wall, setup, dict(zip(network.names, seconds.tolist())), steps)


def _loop(system: scenario.System, network: simulation.Network, rows: int):
    """The C loop's structures for the master's Gauss-Seidel step; ``keep`` holds their memory."""
    ports: list[RealPort] = []

    def port_index(port: RealPort) -> int:
        ports.append(port)
        return len(ports) - 1

    schedule = []
    for fmu in system.order:
        schedule += [(_CODES[kind], port_index(port)) for kind, port in network.feed_calls(fmu)]
        schedule.append((_OP_STEP, network.names.index(fmu)))
    columns = ["time"]
    record_ports = []
    for fmu in dict.fromkeys(p.fmu for p in system.record if p.variable.type == "Real"):
        variables = [p.variable for p in system.record if p.fmu == fmu and p.variable.type == "Real"]
        vrs = [vr for v in variables for vr in v.vrs]
        record_ports.append(port_index(network.instances[fmu].real_port(vrs, np.zeros(len(vrs)))))
        columns += [f"{fmu}.{n}" for v in variables for n in v.element_names()]
    data = np.full((rows, len(columns)), np.nan)
    seconds = np.zeros(len(network.names))
    tables = [(np.ascontiguousarray(t.times, dtype=float),
               np.ascontiguousarray(t.values, dtype=float), t.interpolation == "hold", target)
              for t, target in network.tables]
    keep = {"ports": ports, "rows": data, "tables": tables,
            "c_ports": (_Port * len(ports))(*[_Port(*p.addresses()) for p in ports]),
            "c_fmus": (_Fmu * len(network.names))(
                *[_Fmu(*network.instances[n].step_addresses()) for n in network.names]),
            "c_schedule": (_Operation * len(schedule))(*[_Operation(*op) for op in schedule]),
            "c_tables": (_Table * max(1, len(tables)))(
                *[_Table(times.ctypes.data, values.ctypes.data, len(times), values.shape[1], hold,
                         target.ctypes.data, 0) for times, values, hold, target in tables]),
            "c_record": (ctypes.c_int * max(1, len(record_ports)))(*record_ports)}
    loop = _Loop(ctypes.addressof(keep["c_fmus"]), ctypes.addressof(keep["c_ports"]),
                 ctypes.addressof(keep["c_schedule"]), len(schedule),
                 ctypes.addressof(keep["c_tables"]), len(tables),
                 ctypes.addressof(keep["c_record"]), len(record_ports),
                 data.ctypes.data, len(columns), seconds.ctypes.data)
    keep["loop"] = loop
    return loop, keep, columns, seconds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path, default=DEFAULT_SCENARIO)
    parser.add_argument("--step", type=float, default=1e-3, help="step of the C loop [s]")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    system = scenario.bind(scenario.load(args.scenario, args.overrides))
    ref = run(system, args.step)
    simulated = system.scenario.stop - system.scenario.start
    print(f"{simulated:g} s simulated in {ref.wall_time:.3f} s by the C loop "
          f"({simulated / ref.wall_time:.1f}x real time), {ref.steps} steps of {args.step * 1e3:g} ms; "
          f"setup {ref.setup_time:.3f} s; doStep " +
          ", ".join(f"{n} {t:.3f} s" for n, t in ref.fmu_time.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
