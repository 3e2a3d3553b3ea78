"""The Python executor: runs a run's steps in Python, the readable reference of the C executor.

It takes a step either from a :class:`~master.cosim.schedule.Schedule` (the fixed-step algorithms,
whose operations it makes one by one) or from :class:`~master.cosim.algorithms.Iterative`, and
adapts the step where the scenario asks for it. Per step it advances the time grid, accounts the
statistics, checks the exchanged values and records rows at the recording interval. The FMI 2.0
ports' gets and sets and the arithmetic of all that are native.c's (:mod:`master.kernels`), which
the C executor (:mod:`master.cosim.native`) runs for a fixed-step schedule without Python in every
step; this module keeps the control flow that needs Python (iteration, adaptive steps, FMI 3.0 FMUs).
"""

from __future__ import annotations

import ctypes
import functools
import math
import time
from typing import Callable

import master.kernels as kernels
from master.cosim import algorithms
from master.cosim.system import System
from master.cosim.joint_step import JointStepper
from master.cosim.network import Network
from master.cosim.recording import Recorder
from master.cosim.scenario import Adaptive, Scenario
from master.cosim.schedule import Op, Schedule
from master.cosim.statistics import Statistics
from master.errors import RunFailure, check_interrupt
from master.fmu.instance import FmuError, FmuTerminated, Status

Progress = Callable[[float], None]


def time_grid(s: Scenario) -> kernels.Grid:
    """The communication points of a run and where it records (native.h's Grid), for both
    executors."""
    return kernels.library().grid_make(s.start, s.stop, s.step, s.record.interval or 0.0)


def execute(schedule: Schedule, network: Network, t: float, h: float,
            joints: dict[int, JointStepper], first: int = 0) -> FmuTerminated | None:
    """Make one step's operations from t over h (from the operation ``first`` on; ``joints``: the
    joint steps, by operation). An FMU that ends the simulation does not stop the step: the others
    finish it; returns its FmuTerminated."""
    ended = None
    for op in schedule.operations[first:]:
        code = op.code
        if code == Op.GET:
            op.port.get()
        elif code == Op.SET:
            op.port.set()
        elif code == Op.STEP:
            try:
                network.step(op.fmu, t, h, final=True)
            except FmuTerminated as end:
                ended = ended or end
        elif code == Op.TABLES:
            network.apply_tables(t + h if op.at_end else t)
        elif code == Op.BONDS:
            network.measure_bonds()
        else:
            joints[id(op)].step(t, h)
    return ended


def joint_steppers(network: Network, schedule: Schedule | None) -> dict[int, JointStepper]:
    """The joint steps of a schedule, by operation, for :func:`execute`."""
    return {id(op): JointStepper(network, op.joint)
            for op in (schedule.operations if schedule else []) if op.code == Op.JOINT}


def end_early(recorder: Recorder, stats: Statistics, ended: FmuTerminated, t: float,
              h: float) -> str:
    """Record the last step of a run an FMU ended at its fmi2LastSuccessfulTime; returns the note."""
    h_last = max(ended.time - t, 0.0)
    stats.account(h_last, 1, recorder.network.bond_power, rolls_back=False)
    recorder.record(ended.time, h_last, 1, stats.energy_residual)
    return str(ended)


class _Stepper:
    """One step of the scenario's algorithm: a schedule, or the iteration."""

    def __init__(self, system: System, network: Network, schedule: Schedule | None):
        a = system.scenario.algorithm
        self.schedule = schedule
        self.ended: FmuTerminated | None = None
        self.iterative = None if schedule is not None else algorithms.Iterative(
            a.tolerance, a.abs_tolerance, a.max_iterations, a.relaxation)
        self.joints = joint_steppers(network, schedule)

    def step(self, network: Network, t: float, h: float) -> int:
        if self.iterative is not None:
            return self.iterative.step(network, t, h)
        self.ended = execute(self.schedule, network, t, h, self.joints)
        return 1

    @property
    def unconverged_steps(self) -> int:
        return self.iterative.unconverged_steps if self.iterative else 0


class _Retry:
    """Adaptive steps: a step an FMU refuses (fmi2Discard, the simulation not ended) is taken again
    from t with half the step, down to ``min_step``, with every FMU's state and the inputs of t
    restored. Without adaptive steps, or where an FMU cannot restore its state, Discard fails."""

    def __init__(self, network: Network, options: Adaptive | None):
        self.network = network
        self.min_step = options.min_step if options is not None else math.inf
        self.enabled = options is not None and all(
            i.interface.model_description.coSimulation.canGetAndSetFMUstate
            for i in network.instances.values())
        self.inputs = network.inputs.copy()

    def save(self) -> None:
        if self.enabled:
            self.network.save_states()
            self.inputs[:] = self.network.inputs

    def smaller(self, error: FmuError, h: float) -> float:
        """The step to retry with, after restoring t; raises ``error`` where there is none."""
        if not self.enabled or error.status != Status.DISCARD or h <= self.min_step * (1 + 1e-12):
            raise error
        self.network.restore_states()
        self.network.inputs[:] = self.inputs
        self.network.deliver_all()
        return max(h / 2, self.min_step)


def run(system: System, network: Network, recorder: Recorder, stats: Statistics,
        schedule: Schedule | None, progress: Progress | None) -> str:
    """Step from start to stop; ``schedule`` is None for the iterative algorithm. Returns a note
    where an FMU ended the run early, else ""."""
    s = system.scenario
    stepper = _Stepper(system, network, schedule)
    controller = algorithms.StepController(s.algorithm.adaptive) if s.algorithm.adaptive else None
    grid = time_grid(s)
    clock = kernels.Clock(0, s.start, s.start + grid.interval)
    lib = kernels.library()
    advance = functools.partial(lib.clock_advance, ctypes.addressof(grid), ctypes.addressof(clock))
    adapts, rolls_back = controller is not None, schedule is None
    counters, bonds = ctypes.addressof(stats.counters), network.bond_power
    t, h = s.start, s.step
    recorder.record(t, 0.0, 0, 0.0)
    last_report = time.perf_counter()
    retry = _Retry(network, s.algorithm.adaptive)
    while (clock.k < grid.steps) if not adapts else (t < s.stop):
        h_k = min(h, s.stop - t) if adapts else lib.grid_step(grid, clock.k)
        retry.save()
        try:
            iterations = stepper.step(network, t, h_k)
        except FmuError as error:
            h = retry.smaller(error, h_k)
            stats.rollbacks += 1
            continue
        if stepper.ended is not None:
            stats.unconverged_steps = stepper.unconverged_steps
            return end_early(recorder, stats, stepper.ended, t, h_k)
        records = advance(h_k, adapts, counters, iterations, bonds.residual_address, bonds.count,
                          rolls_back)
        t = clock.t
        check_interrupt()
        bad = network.non_finite_input()
        if bad:
            raise RunFailure(f"{bad} in the step to t = {t:.9g} s: the simulation diverged")
        if records:
            recorder.record(t, h_k, iterations, stats.energy_residual)
        if controller is not None:
            h = controller.next_step(h_k, network.bond_residual, network.bond_exchanged)
        if progress is not None and time.perf_counter() - last_report > 0.2:
            progress(t)
            last_report = time.perf_counter()
    stats.unconverged_steps = stepper.unconverged_steps
    if progress is not None:
        progress(t)
    return ""
