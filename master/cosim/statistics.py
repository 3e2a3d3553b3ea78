"""What a run did and what it cost, accumulated step by step.

The numbers each step adds to live in one C structure (native.h's ``Stats``), which native.c's
``stats_account`` adds to in both executors, at the end of each step (``clock_advance``, which the
C executor's loop and the Python executor's call) and for a last step an FMU ended early
(:meth:`Statistics.account`). Nothing is copied between the two.
"""

from __future__ import annotations

import ctypes
import math

import master.kernels as kernels


def _counter(name: str) -> property:
    """A field of the shared Stats structure, read and written as an attribute."""
    return property(lambda self: getattr(self.counters, name),
                    lambda self, value: setattr(self.counters, name, value))


class Statistics:
    """What a run did and what it cost.

    ===================  ========================================================================
    steps                steps taken
    rollbacks            steps or passes taken again (a refused step, an iteration's pass)
    iterations_total     passes over all steps; iterations_max the most in one step
    unconverged_steps    iterative steps that ended without converging
    step_min, step_max   the smallest and largest step [s]
    energy_residual      sum over steps and bonds of residual power * h [J]; energy_residual_abs
                         the same with absolute values; power_residual_max the largest |residual|
                         of any bond in any step [W]
    wall_time            the whole run's wall seconds, including initialization; stepping_time of
                         it the executor's, from the start to the stop time; stepping_cpu the
                         process's CPU seconds meanwhile
    fmu_time             seconds in doStep, per FMU
    simulated_time       seconds simulated
    executor             which executor ran the steps: "native" (C) or "python"
    ===================  ========================================================================
    """

    steps = _counter("steps")
    rollbacks = _counter("rollbacks")
    iterations_total = _counter("iterations_total")
    iterations_max = _counter("iterations_max")
    step_min = _counter("step_min")
    step_max = _counter("step_max")
    energy_residual = _counter("energy_residual")
    energy_residual_abs = _counter("energy_residual_abs")
    power_residual_max = _counter("power_residual_max")
    simulated_time = _counter("simulated_time")

    def __init__(self) -> None:
        self.counters = kernels.Stats(step_min=math.inf)  # what native.c adds each step to
        self.unconverged_steps = 0
        self.wall_time = 0.0
        self.stepping_time = 0.0
        self.stepping_cpu = 0.0
        self.fmu_time: dict[str, float] = {}
        self.executor = "python"
        self._account = kernels.library().stats_account
        self._counters = ctypes.byref(self.counters)

    def as_dict(self) -> dict:
        numbers = {name: getattr(self, name) for name in (
            "steps", "rollbacks", "iterations_total", "iterations_max", "unconverged_steps",
            "step_min", "step_max", "energy_residual", "energy_residual_abs",
            "power_residual_max", "wall_time", "stepping_time", "stepping_cpu", "fmu_time",
            "simulated_time", "executor")}
        master = self.wall_time - sum(self.fmu_time.values())
        return {**numbers, "master_time": master,
                "real_time_factor": self.simulated_time / self.wall_time if self.wall_time else None,
                "step_min": None if self.steps == 0 else self.step_min}

    def account(self, h: float, iterations: int, bonds: kernels.BondPower,
                rolls_back: bool = False) -> None:
        """Add one step of ``h`` that took ``iterations`` passes and left the bonds' residual."""
        self._account(self._counters, h, iterations, bonds.residual_address, bonds.count,
                      rolls_back)
