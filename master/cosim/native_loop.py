"""The fixed-step run loop in C: the master's loop without Python in every step.

A fixed-step ``gauss_seidel`` run spends most of its master time on the same few FMI calls every
step. This module hands those calls, in the order :class:`master.cosim.simulation.Network` makes them
(:meth:`~master.cosim.simulation.Network.feed_calls`), to ``native_loop.c``, which repeats them, measures the
power bonds, accumulates the statistics and writes the recorder's rows itself. The numbers are those
of the Python loop (tests/master/test_native_loop.py compares the two); the scenario option
``algorithm.native: false`` runs the Python loop instead.

The ``monolithic`` algorithm runs here only. Its step feeds every FMU with the outputs of t, then
integrates the two FMUs of ``algorithm.joint`` as one system in a joint linearly implicit Euler step
(the coupling spring between their ports taken at the end of the step, with the coupling's
linearized law), then steps the other FMUs. With the human and the exoskeleton this is the
monolithic reference of the co-simulation: one process, one integration, no coupling lag.

The C file is compiled on first use with the system's C compiler (``$CC``, default ``cc``) into
``build/``; without a compiler the Python loop runs, with a warning (a monolithic run fails).
"""

from __future__ import annotations

import ctypes
import hashlib
import logging
import math
import os
import subprocess
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from master.fmu import build
from master.cosim import simulation
from master.fmu.instance import FmuError, IntegerPort, RealPort
from master.cosim.scenario import ScenarioError

if TYPE_CHECKING:
    from master.cosim.scenario import System

log = logging.getLogger("exocosim.native_loop")

SOURCE = Path(__file__).with_name("native_loop.c")
LINEAR = build.SHARED / "linear.c"  # the dense solver the FMUs use too
CFLAGS = ["-std=c11", "-O2", "-fPIC", "-shared", "-D_POSIX_C_SOURCE=199309L"]
STEPS_PER_CALL = 250  # between returns to Python (progress, Ctrl-C): a few ms of wall time

_OP_GET, _OP_SET, _OP_STEP, _OP_JOINT = 0, 1, 2, 3
(_PAUSED, _DONE, _FMI_FAILED, _INPUT_NOT_FINITE, _RECORD_NOT_FINITE, _RECORD_FULL,
 _JOINT_SINGULAR) = range(7)


# The structures of native_loop.c.
class _Port(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("get", ctypes.c_void_p), ("set", ctypes.c_void_p),
                ("vrs", ctypes.c_void_p), ("n", ctypes.c_size_t), ("buffer", ctypes.c_void_p),
                ("integer", ctypes.c_int)]


class _Fmu(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("do_step", ctypes.c_void_p)]


class _Side(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("system", ctypes.c_void_p),
                ("finish", ctypes.c_void_p), ("n", ctypes.c_int), ("fmu", ctypes.c_int)]


class _Joint(ctypes.Structure):
    _fields_ = [("side", _Side * 2), ("K", ctypes.c_void_p), ("D", ctypes.c_void_p),
                ("work", ctypes.c_void_p)]


class _Operation(ctypes.Structure):
    _fields_ = [("code", ctypes.c_int), ("index", ctypes.c_int)]


class _Table(ctypes.Structure):
    _fields_ = [("times", ctypes.c_void_p), ("values", ctypes.c_void_p), ("rows", ctypes.c_int),
                ("width", ctypes.c_int), ("hold", ctypes.c_int), ("target", ctypes.c_void_p),
                ("cursor", ctypes.c_int)]


class _Bond(ctypes.Structure):
    _fields_ = [("force_out", ctypes.c_void_p), ("velocity_out", ctypes.c_void_p),
                ("force_held", ctypes.c_void_p), ("velocity_held", ctypes.c_void_p),
                ("n", ctypes.c_int)]


class _Loop(ctypes.Structure):
    _fields_ = [("fmus", ctypes.c_void_p), ("ports", ctypes.c_void_p),
                ("schedule", ctypes.c_void_p), ("schedule_length", ctypes.c_int),
                ("joints", ctypes.c_void_p),
                ("tables", ctypes.c_void_p), ("table_count", ctypes.c_int),
                ("bonds", ctypes.c_void_p), ("bond_count", ctypes.c_int),
                ("bond_residual", ctypes.c_void_p),
                ("inputs", ctypes.c_void_p), ("input_count", ctypes.c_int),
                ("record_ports", ctypes.c_void_p), ("record_count", ctypes.c_int),
                ("rows", ctypes.c_void_p), ("row_width", ctypes.c_int),
                ("row_capacity", ctypes.c_long), ("fmu_seconds", ctypes.c_void_p),
                ("start", ctypes.c_double), ("stop", ctypes.c_double), ("step", ctypes.c_double),
                ("interval", ctypes.c_double), ("steps_total", ctypes.c_long)]


class _State(ctypes.Structure):
    _fields_ = [("k", ctypes.c_long), ("t", ctypes.c_double), ("next_record", ctypes.c_double),
                ("rows", ctypes.c_long), ("simulated_time", ctypes.c_double),
                ("energy_residual", ctypes.c_double), ("energy_residual_abs", ctypes.c_double),
                ("power_residual_max", ctypes.c_double), ("step_min", ctypes.c_double),
                ("step_max", ctypes.c_double), ("failed_code", ctypes.c_int),
                ("failed_index", ctypes.c_int), ("fmi_status", ctypes.c_int)]


_library: ctypes.CDLL | None = None
_compile_failed = False


def library() -> ctypes.CDLL | None:
    """native_loop.c compiled (once per version of the source), or None if it cannot be (no C
    compiler, no writable build folder): the Python loop then runs, with a warning."""
    global _library, _compile_failed
    if _library is not None or _compile_failed:
        return _library
    digest = hashlib.sha256(SOURCE.read_bytes() + LINEAR.read_bytes()
                            + " ".join(CFLAGS).encode()).hexdigest()[:16]
    path = build.REPO / "build" / f"native_loop-{digest}.so"
    try:
        if not path.exists():
            _compile(path)
    except (OSError, subprocess.CalledProcessError) as error:
        detail = (getattr(error, "stderr", "") or str(error)).strip()
        log.warning("the native run loop could not be compiled, the Python loop runs instead: %s",
                    detail.splitlines()[-1] if detail else type(error).__name__)
        _compile_failed = True
        return None
    _library = ctypes.CDLL(str(path))
    _library.native_run.argtypes = [ctypes.POINTER(_Loop), ctypes.POINTER(_State), ctypes.c_long]
    _library.native_run.restype = ctypes.c_int
    _library.joint_work_size.argtypes = [ctypes.c_int, ctypes.c_int]
    _library.joint_work_size.restype = ctypes.c_long
    return _library


def _compile(path: Path) -> None:
    """Compile native_loop.c into path (atomically: a concurrent run never loads half a file)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=path.parent) as scratch:
        made = Path(scratch) / path.name
        command = [os.environ.get("CC", "cc"), *CFLAGS, f"-I{build.fmi_headers()}",
                   f"-I{build.SHARED}", str(SOURCE), str(LINEAR), "-o", str(made), "-lm"]
        subprocess.run(command, check=True, capture_output=True, text=True)
        os.replace(made, path)


def applies(system: "System") -> bool:
    """Whether a scenario's run uses the native loop: fixed-step ``gauss_seidel``, no String
    recorded, ``algorithm.native`` on, and a C compiler at hand; or ``monolithic`` (which raises
    SimulationError without a compiler)."""
    a = system.scenario.algorithm
    if a.name == "monolithic":
        if library() is None:
            raise simulation.SimulationError("the monolithic algorithm runs in the native loop, "
                                             "which could not be compiled (no C compiler?)")
        return True
    return (a.name == "gauss_seidel" and a.adaptive is None and a.native
            and all(p.variable.type != "String" for p in system.record) and library() is not None)


class _Plan:
    """The C structures of one run; holds the memory they point into."""

    def __init__(self, system: "System", network: "simulation.Network",
                 recorder: "simulation.Recorder"):
        s = system.scenario
        self.ports: list[RealPort | IntegerPort] = []
        self.operations: list[tuple[int, int]] = []
        self.joints: list[_Joint] = []
        self.joint_work = np.zeros(0)  # the joint step's scratch memory
        if system.joint is None:
            for fmu in system.order:
                self._feed(network, fmu)
                self.operations.append((_OP_STEP, network.names.index(fmu)))
        else:
            self._joint_schedule(system, network)
        for bond in network.bonds:  # as _BondMeter.measure: its outputs after the steps
            self.operations += [(_OP_GET, self._port(port)) for port in bond.ports()]
        record_ports = [self._port(source if isinstance(source, RealPort) else
                                   IntegerPort(source[0], source[1].variable))
                        for source in recorder.sources()]
        tables = [(np.ascontiguousarray(t.times, dtype=float),
                   np.ascontiguousarray(t.values, dtype=float), t.interpolation == "hold", target)
                  for t, target in network.tables]
        self.tables = tables
        self.bond_residual = np.zeros(max(1, len(network.bonds)))
        self.fmu_seconds = np.zeros(len(network.names))
        self.c_ports = (_Port * len(self.ports))(
            *[_Port(*p.addresses(), isinstance(p, IntegerPort)) for p in self.ports])
        self.c_fmus = (_Fmu * len(network.names))(
            *[_Fmu(*network.instances[n].step_addresses()) for n in network.names])
        self.c_schedule = (_Operation * len(self.operations))(
            *[_Operation(*op) for op in self.operations])
        self.c_joints = (_Joint * max(1, len(self.joints)))(*self.joints)
        self.c_tables = (_Table * max(1, len(tables)))(
            *[_Table(times.ctypes.data, values.ctypes.data, len(times), values.shape[1], hold,
                     target.ctypes.data, 0) for times, values, hold, target in tables])
        self.c_bonds = (_Bond * max(1, len(network.bonds)))(
            *[_Bond(b.force_out.ctypes.data, b.velocity_out.ctypes.data, b.force_held.ctypes.data,
                    b.velocity_held.ctypes.data, len(b.force_held)) for b in network.bonds])
        self.c_record = (ctypes.c_int * max(1, len(record_ports)))(*record_ports)
        self.loop = _Loop(
            ctypes.addressof(self.c_fmus), ctypes.addressof(self.c_ports),
            ctypes.addressof(self.c_schedule), len(self.operations),
            ctypes.addressof(self.c_joints), ctypes.addressof(self.c_tables), len(tables),
            ctypes.addressof(self.c_bonds), len(network.bonds), self.bond_residual.ctypes.data,
            network.inputs.ctypes.data, len(network.inputs),
            ctypes.addressof(self.c_record), len(record_ports),
            0, len(recorder.columns), 0, self.fmu_seconds.ctypes.data,
            s.start, s.stop, s.step, s.record.interval or 0.0, simulation.steps_total(s))
        self.network = network
        self.recorder = recorder
        self.point_at_rows()

    def _port(self, port: RealPort | IntegerPort) -> int:
        self.ports.append(port)
        return len(self.ports) - 1

    def _feed(self, network: "simulation.Network", fmu: str, done: set | None = None) -> None:
        """The calls that feed ``fmu``, less those already in ``done`` (same call, same port)."""
        for kind, port in network.feed_calls(fmu):
            if done is not None:
                if (kind, id(port)) in done:
                    continue
                done.add((kind, id(port)))
            self.operations.append((_OP_GET if kind == "get" else _OP_SET, self._port(port)))

    def _joint_schedule(self, system: "System", network: "simulation.Network") -> None:
        """Monolithic: feed both sides with the outputs of t, read the coupling's law, take the
        joint step, then feed and step every other FMU."""
        joint = system.joint
        done: set = set()
        for fmu in joint.sides:
            self._feed(network, fmu, done)
        law = [network.instances[p.fmu].real_port(p.variable.vrs, np.zeros(p.variable.size))
               for p in (joint.stiffness, joint.damping)]
        self.operations += [(_OP_GET, self._port(reader)) for reader in law]
        try:
            sides = [network.instances[fmu].joint_addresses() for fmu in joint.sides]
        except FmuError as error:  # a mistake in the scenario, found only in the FMU's binary
            raise ScenarioError(f"{system.scenario.source or 'scenario'}: algorithm.joint.sides: "
                                f"{error.fmu}: {error.message}") from None
        self.joint_work = np.zeros(library().joint_work_size(sides[0][3], sides[1][3]))
        self.joints.append(_Joint(
            (_Side * 2)(*[_Side(*address, network.names.index(fmu))
                          for address, fmu in zip(sides, joint.sides)]),
            law[0].buffer.ctypes.data, law[1].buffer.ctypes.data, self.joint_work.ctypes.data))
        self.operations.append((_OP_JOINT, 0))
        for fmu in system.order:
            if fmu not in joint.sides:
                self._feed(network, fmu)
                self.operations.append((_OP_STEP, network.names.index(fmu)))

    def point_at_rows(self) -> None:
        """Tell the loop where the recorder's rows are (again after they grew)."""
        self.loop.rows = self.recorder.data.ctypes.data
        self.loop.row_capacity = len(self.recorder.data)

    def fmi_error(self, state: _State) -> FmuError:
        """The error of the FMI call that failed, as the Python loop would raise it."""
        code, index = state.failed_code, state.failed_index
        h = min(self.loop.step, self.loop.stop - state.t)
        if code in (_OP_STEP, _OP_JOINT):
            name = self.network.names[index]
            call = f"{'fmi2DoStep' if code == _OP_STEP else 'joint step'}(t={state.t:.9g}, " \
                   f"h={h:.3g})"
        else:
            port = self.ports[index]
            name = port.instance.name
            call = port.call if isinstance(port, IntegerPort) else \
                "fmi2GetReal" if code == _OP_GET else "fmi2SetReal"
        return FmuError(name, call, state.fmi_status, self.network.instances[name]._last_error())


def run(system: "System", network: "simulation.Network", recorder: "simulation.Recorder",
        stats: "simulation.Statistics", progress: "simulation.Progress | None") -> None:
    """The run loop of :func:`master.cosim.simulation.run` for a run where :func:`applies` holds."""
    lib = library()
    plan = _Plan(system, network, recorder)
    s = system.scenario
    recorder.record(s.start, 0.0, 0, 0.0)
    state = _State(k=0, t=s.start, next_record=s.start + (s.record.interval or 0.0),
                   rows=recorder.count, step_min=math.inf)
    last_report = time.perf_counter()
    code = _PAUSED
    try:
        while code != _DONE:
            code = lib.native_run(ctypes.byref(plan.loop), ctypes.byref(state),
                                  state.k + STEPS_PER_CALL)
            recorder.count = state.rows
            if code == _RECORD_FULL:
                recorder.grow()
                plan.point_at_rows()
            elif code == _FMI_FAILED:
                raise plan.fmi_error(state)
            elif code == _JOINT_SINGULAR:
                raise simulation.SimulationError(
                    f"the joint step of {' and '.join(system.joint.sides)} is singular at t = "
                    f"{state.t:.9g} s (a negative stiffness or damping at the coupling?)")
            elif code == _INPUT_NOT_FINITE:
                raise simulation.SimulationError(
                    f"{network.non_finite_input()} in the step to t = {state.t:.9g} s: the "
                    "simulation diverged")
            elif code == _RECORD_NOT_FINITE:
                recorder.check_row(recorder.count - 1)
            if progress is not None and time.perf_counter() - last_report > 0.2:
                progress(state.t)
                last_report = time.perf_counter()
    finally:
        recorder.count = state.rows
        for name, seconds in zip(network.names, plan.fmu_seconds):
            network.step_time[name] += float(seconds)
        stats.steps = stats.iterations_total = state.k
        stats.iterations_max = 1 if state.k else 0
        stats.simulated_time = state.simulated_time
        stats.energy_residual = state.energy_residual
        stats.energy_residual_abs = state.energy_residual_abs
        stats.power_residual_max = state.power_residual_max
        stats.step_min, stats.step_max = state.step_min, state.step_max
    if progress is not None:
        progress(state.t)
