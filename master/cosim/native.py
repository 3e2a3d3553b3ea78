"""The C executor: runs a fixed-step schedule without Python in every step.

A fixed-step run spends most of its master time on the same few FMI calls every step. This module
hands those calls, the :class:`~master.cosim.schedule.Schedule` the algorithm made, to ``native.c``,
which repeats them, accumulates the statistics and writes the recorder's rows itself, with the same
operations the Python executor (:mod:`master.cosim.executor`) calls one by one (the ports' gets and
sets, the joint step, the bonds' power, the statistics, the time grid, a row's master columns and
recorded values, the table inputs): the numbers are the same (tests/master/cosim/test_native.py
compares the two). The scenario option ``algorithm.native: false`` runs the Python executor
instead.

``native.c`` and the structures that mirror ``native.h`` are :mod:`master.kernels`'s; without
a compiler no run starts (both executors need its operations). The ports are the FMU layer's own
(:class:`~master.fmu.instance.RealPort`, :class:`~master.fmu.instance.IntegerPort`): the loop
copies their ``port`` structures and calls the same ``port_call`` on them.
"""

from __future__ import annotations

import ctypes
import time

import numpy as np

from master.cosim.system import System
from master.cosim.executor import (Progress, end_early, execute, joint_steppers,
                                   time_grid)
from master.cosim.joint_step import JointStepper
from master.cosim.network import Network, ValuePort
import master.kernels as kernels
from master.cosim import recording, results
from master.cosim.recording import Recorder
from master.cosim.schedule import Op, Schedule
from master.cosim.statistics import Statistics
from master.errors import RunFailure, check_interrupt
from master.fmu.instance import FmuError, FmuTerminated, Instance, IntegerPort, RealPort
from master.fmu.interface import Variable


STEPS_PER_CALL = 250  # between returns to Python (progress, Ctrl-C): a few ms of wall time

# native_run's return codes (native.h).
(_PAUSED, _DONE, _FMI_FAILED, _INPUT_NOT_FINITE, _RECORD_NOT_FINITE, _RECORD_FULL,
 _JOINT_SINGULAR, _NO_MEMORY) = range(8)


def applies(system: System) -> bool:
    """Whether a run uses the C executor: a fixed-step schedule, ``algorithm.native`` on, FMI 2.0
    FMUs only (the C executor makes FMI 2.0 calls) and no String recorded (its rows are numbers:
    text columns are gathered by the Python executor's recorder). Compiles native.c, which either
    executor needs (:class:`master.kernels.KernelsUnavailable` where it cannot be)."""
    a = system.scenario.algorithm
    kernels.library()
    return (not a.rolls_back and a.adaptive is None and a.native
            and not any(iface.fmi3 for iface in system.interfaces.values())
            and not any(p.variable.type in recording.TEXT_TYPES for p in system.record))


# ---- String connections -----------------------------------------------------------------------

class _StringEnd:
    """One end of a String connection as the C executor calls it: the FMU's fmi2GetString (the
    source) or fmi2SetString (the target) on the connection's copies (:attr:`port`, as an
    :class:`~master.fmu.instance.IntegerPort`'s, with the copies' Strings structure as buffer)."""

    call, set_call = "fmi2GetString", "fmi2SetString"

    def __init__(self, instance: Instance, variable: Variable, copies: "_StringCopies"):
        self.instance = instance
        self.copies = copies
        self._vrs = (ctypes.c_uint * variable.size)(*variable.vrs)
        functions = instance.library.functions
        self.port = kernels.Port(instance.component,
                                 ctypes.cast(functions[self.call], ctypes.c_void_p).value,
                                 ctypes.cast(functions[self.set_call], ctypes.c_void_p).value,
                                 ctypes.addressof(self._vrs), len(self._vrs),
                                 ctypes.addressof(copies.strings), kernels.PORT_STRING, 1.0, 0.0)


class _StringCopies:
    """A String connection's values in memory the master owns (native.h, Strings): the C executor
    copies what fmi2GetString returns into them and sends them with fmi2SetString. They start as
    the Python executor's values (:meth:`take`) and hand their last ones back to it
    (:meth:`release`), so that either executor can go on from the other's exchange."""

    def __init__(self, connection: ValuePort, instances: dict[str, Instance]):
        wire = connection.wire
        self.connection = connection
        self.n = wire.source.variable.size
        self._copies = (ctypes.c_char_p * self.n)()
        self._capacity = (ctypes.c_size_t * self.n)()
        self._fetched = (ctypes.c_char_p * self.n)()
        self.strings = kernels.Strings(ctypes.addressof(self._copies), ctypes.addressof(self._capacity),
                                ctypes.addressof(self._fetched))
        self.source = _StringEnd(instances[wire.source.fmu], wire.source.variable, self)
        self.target = _StringEnd(instances[wire.target.fmu], wire.target.variable, self)

    def take(self) -> None:
        """Copy the connection's values as the Python executor left them."""
        for i, text in enumerate(self.connection.value or []):
            if not kernels.library().strings_store(ctypes.byref(self.strings), i, text.encode()):
                raise RunFailure(f"{self.connection.wire}: no memory left to copy its String")

    def release(self) -> None:
        """Hand the values back to the connection's Python side and free the copies."""
        if self._copies[0] is not None:
            self.connection.value = [text.decode(errors="replace") for text in self._copies]
        kernels.library().strings_release(ctypes.byref(self.strings), self.n)


# ---- one run ----------------------------------------------------------------------------------

class _Plan:
    """The C structures of one run; holds the memory they point into."""

    def __init__(self, system: System, network: Network, recorder: Recorder, stats: Statistics,
                 schedule: Schedule):
        self.network, self.recorder = network, recorder
        self.ports: list[RealPort | IntegerPort | _StringEnd] = []
        self._index: dict[int, int] = {}
        self.strings: dict[int, _StringCopies] = {}  # by connection
        self.joints: list[JointStepper] = []
        operations = [(int(op.code), self._operand(op)) for op in schedule.operations]
        bond_reads = [self._port(port) for port in network.bond_reads]
        record_ports = [self._port(source) for source in recorder.sources()]
        self.tables = [f.kernel for f in network.tables]   # the Python executor's own tables
        self.fmu_seconds = np.zeros(len(network.names))
        self.c_ports = (kernels.Port * max(1, len(self.ports)))(*[p.port for p in self.ports])
        self.c_fmus = (kernels.Fmu * len(network.names))(
            *[kernels.Fmu(*network.instances[n].step_addresses()) for n in network.names])
        self.c_schedule = (kernels.Operation * len(operations))(
            *[kernels.Operation(*op) for op in operations])
        self.c_joints = (kernels.Joint * max(1, len(self.joints)))(
            *[joint.kernel.joint for joint in self.joints])
        self.c_tables = (kernels.Table * max(1, len(self.tables)))(*[k.table for k in self.tables])
        self.c_bond_reads = (ctypes.c_int * max(1, len(bond_reads)))(*bond_reads)
        self.c_record = (ctypes.c_int * max(1, len(record_ports)))(*record_ports)
        power = network.bond_power
        self.loop = kernels.Loop(
            ctypes.addressof(self.c_fmus), ctypes.addressof(self.c_ports),
            ctypes.addressof(self.c_schedule), len(operations),
            ctypes.addressof(self.c_joints), ctypes.addressof(self.c_tables), len(self.tables),
            ctypes.addressof(power.bonds), power.count, ctypes.addressof(self.c_bond_reads),
            len(bond_reads), power.residual_address, power.exchanged.ctypes.data,
            network.inputs.ctypes.data, len(network.inputs),
            ctypes.addressof(self.c_record), len(record_ports),
            0, len(recorder.columns), 0, self.fmu_seconds.ctypes.data,
            ctypes.addressof(stats.counters), time_grid(system.scenario))
        self.point_at_rows()

    def _port(self, port: RealPort | IntegerPort | _StringEnd) -> int:
        """The index of a port in the C port table (each port once)."""
        key = id(port)
        if key not in self._index:
            self._index[key] = len(self.ports)
            self.ports.append(port)
        return self._index[key]

    def _operand(self, op) -> int:
        if op.code in (Op.GET, Op.SET):
            port = op.port
            if isinstance(port, ValuePort):  # its read from the source, its write to the target
                if port.source is None:  # a String connection
                    port = self._string_copies(port)
                port = port.source if op.code == Op.GET else port.target
            return self._port(port)
        if op.code == Op.STEP:
            return self.network.names.index(op.fmu)
        if op.code == Op.TABLES:
            return int(op.at_end)
        if op.code == Op.JOINT:
            self.joints.append(JointStepper(self.network, op.joint))
            return len(self.joints) - 1
        return 0

    def _string_copies(self, connection: ValuePort) -> _StringCopies:
        """The C executor's copies of a String connection (made once)."""
        key = id(connection)
        if key not in self.strings:
            self.strings[key] = _StringCopies(connection, self.network.instances)
        return self.strings[key]

    def take_strings(self) -> None:
        """Fill the String connections' copies with the values the Python side holds."""
        for copies in self.strings.values():
            copies.take()

    def release_strings(self) -> None:
        """Free the String connections' copies, their values handed back to Python."""
        for copies in self.strings.values():
            copies.release()

    def point_at_rows(self) -> None:
        """Tell the loop where the recorder's chunk of rows is."""
        self.loop.rows = self.recorder.data.ctypes.data
        self.loop.row_capacity = len(self.recorder.data)

    def ended(self, state: kernels.State) -> FmuTerminated:
        """The FMU that ended the simulation in the failed step; raises the error of any other
        failure."""
        failure = state.failure
        if failure.code == Op.STEP:
            instance = self.network.instances[self.network.names[failure.index]]
            try:
                instance.raise_step_failure(state.clock.t, self.step(state), failure.status)
            except FmuTerminated as end:
                return end
        raise self.fmi_error(state)

    def fmi_error(self, state: kernels.State) -> FmuError:
        """The error of the FMI call that failed, as the Python executor would raise it."""
        failure = state.failure
        code, index = failure.code, failure.index
        if code == Op.JOINT:
            return self.joints[0].error(0, failure, state.clock.t, self.step(state))
        if code == Op.STEP:
            name = self.network.names[index]
            call = f"fmi2DoStep(t={state.clock.t:.9g}, h={self.step(state):.3g})"
        else:
            port = self.ports[index]
            name = port.instance.name
            call = port.call if code == Op.GET else port.set_call
        return self.network.instances[name].failure(call, failure.status)

    def step(self, state: kernels.State) -> float:
        """The step that starts at the state's time."""
        return kernels.library().grid_step(self.loop.grid, state.clock.k)


def run(system: System, network: Network, recorder: Recorder, stats: Statistics,
        schedule: Schedule, progress: Progress | None) -> str:
    """Step from start to stop in C (the run loop of :func:`master.cosim.simulation.run`). Where an
    FMU ends the simulation, the Python executor finishes that step; returns its note, else ""."""
    lib = kernels.library()
    plan = _Plan(system, network, recorder, stats, schedule)
    s = system.scenario
    recorder.record(s.start, 0.0, 0, 0.0)
    state = kernels.State(kernels.Clock(0, s.start, s.start + plan.loop.grid.interval),
                          rows=recorder.count)
    last_report = time.perf_counter()
    code = _PAUSED
    ended = None
    try:
        plan.take_strings()
        while code != _DONE:
            code = lib.native_run(ctypes.byref(plan.loop), ctypes.byref(state),
                                  state.clock.k + STEPS_PER_CALL)
            recorder.count = state.rows
            recorder.check()  # the rows of this call: finite, inside the scenario's limits
            check_interrupt()
            if code == _RECORD_FULL:
                with results.signals_deferred():  # the loop's count and the recorder's agree
                    recorder.flush()
                    state.rows = recorder.count
            elif code == _FMI_FAILED:
                ended = plan.ended(state)
                break
            elif code == _JOINT_SINGULAR:  # a system has one joint
                raise plan.joints[0].error(-1, state.failure, state.clock.t, plan.step(state))
            elif code == _NO_MEMORY:
                raise RunFailure(f"{plan.ports[state.failure.index].instance.name}: no memory left "
                                 f"to copy the String it returned at t = {state.clock.t:.9g} s")
            elif code == _INPUT_NOT_FINITE:
                raise RunFailure(f"{network.non_finite_input()} in the step to t = {state.clock.t:.9g} s: "
                                 "the simulation diverged")
            if progress is not None and time.perf_counter() - last_report > 0.2:
                progress(state.clock.t)
                last_report = time.perf_counter()
    finally:
        plan.release_strings()  # before the Python executor finishes an ended step with them
        recorder.count = state.rows
        for name, seconds in zip(network.names, plan.fmu_seconds):
            network.step_time[name] += float(seconds)
    if ended is not None:
        h = plan.step(state)
        rest = 1 + next(i for i, op in enumerate(schedule.operations)
                        if op.code == Op.STEP and op.fmu == ended.fmu)
        execute(schedule, network, state.clock.t, h, joint_steppers(network, schedule), rest)
        return end_early(recorder, stats, ended, state.clock.t, h)
    if progress is not None:
        progress(state.clock.t)
    return ""
