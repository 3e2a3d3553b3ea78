"""Co-simulation algorithms: how one communication step advances the coupled FMUs.

Each algorithm advances a :class:`master.cosim.simulation.Network` from t to t + h and leaves every input
holding the value it should have for the next step. The three schemes:

``jacobi``
    every FMU steps with the inputs of t, then all outputs are exchanged at once (as libcosim's
    fixed-step algorithm does, so an exported SSP gives the same numbers there);
``gauss_seidel``
    the FMUs step one after the other in an order; each takes its inputs just before it steps, so it
    sees the outputs that FMUs earlier in the order already computed for t + h; an FMU whose outputs
    feed directly through (the coupling spring) is re-evaluated with its newest inputs before its
    outputs are read;
``iterative``
    the step is repeated, with every FMU rolled back to its state at t, until the exchanged inputs no
    longer change (a fixed point: each input equals its source's output at t + h, an implicit coupling).

Optionally the communication step adapts to the energy residual of the power bonds
(:class:`StepController`, after Sadjina & Pedersen 2020, "Energy conservation and coupling error
reduction in non-iterative co-simulations").
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:
    from master.cosim.scenario import Adaptive, Algorithm
    from master.cosim.simulation import Network


class Stepper(Protocol):
    """One communication step of the coupled system; returns the number of passes it took."""

    rolls_back: bool           # the step restores FMU states (each extra pass is a rollback)
    unconverged_steps: int     # steps that ended without meeting the convergence test

    def step(self, network: "Network", t: float, h: float) -> int: ...


class Jacobi:
    """All FMUs step in parallel on the inputs of t; the exchange follows the step."""

    rolls_back = False
    unconverged_steps = 0

    def step(self, network: "Network", t: float, h: float) -> int:
        for fmu in network.names:
            network.step(fmu, t, h, final=True)
        network.measure_bonds()
        network.fetch_all()
        network.apply_tables(t + h)
        network.deliver_all()
        return 1


class GaussSeidel:
    """The FMUs step in ``order``; each is fed with the newest outputs just before it steps."""

    rolls_back = False
    unconverged_steps = 0

    def __init__(self, order: list[str]):
        self.order = order

    def step(self, network: "Network", t: float, h: float) -> int:
        network.apply_tables(t)
        for fmu in self.order:
            network.feed(fmu)
            network.step(fmu, t, h, final=True)
        network.measure_bonds()
        return 1


class Iterative:
    """Repeat the step with rollback until the coupling inputs converge (fixed-point iteration).

    Convergence: every fed input changes by at most ``abs_tolerance + tolerance * |value|`` between
    two passes. ``relaxation`` < 1 blends the new inputs with the previous ones, which extends the
    range of step sizes where the iteration contracts for stiff couplings. A step that has not
    converged after ``max_iterations`` passes keeps the last pass and is counted as unconverged.
    """

    rolls_back = True

    def __init__(self, tolerance: float, abs_tolerance: float, max_iterations: int, relaxation: float):
        self.tolerance = tolerance
        self.abs_tolerance = abs_tolerance
        self.max_iterations = max_iterations
        self.relaxation = relaxation
        self.unconverged_steps = 0

    def step(self, network: "Network", t: float, h: float) -> int:
        network.save_states()
        network.apply_tables(t + h)  # implicit: every input takes its value at the end of the step
        network.deliver_all()
        guess = network.inputs.copy()
        for iteration in range(1, self.max_iterations + 1):
            if iteration > 1:
                network.restore_states()
                network.inputs[:] = guess
                network.deliver_all()
            for fmu in network.names:
                network.step(fmu, t, h, final=False)
            network.measure_bonds()
            network.exchange()  # feedthrough FMUs re-evaluated: inputs now hold outputs at t + h
            new = network.inputs
            if self.relaxation != 1.0:
                new[:] = guess + self.relaxation * (new - guess)
            converged = bool(np.all(np.abs(new - guess) <= self.abs_tolerance
                                    + self.tolerance * np.abs(new)))
            guess[:] = new
            if converged:
                break
        else:
            self.unconverged_steps += 1
        network.deliver_all()
        return iteration


def make(options: "Algorithm", order: list[str]) -> Stepper:
    """The stepper a scenario's ``algorithm`` section asks for."""
    if options.name == "jacobi":
        return Jacobi()
    if options.name == "gauss_seidel":
        return GaussSeidel(order)
    return Iterative(options.tolerance, options.abs_tolerance, options.max_iterations,
                     options.relaxation)


def derive_order(names: list[str], edges: set[tuple[str, str]], feedthrough: set[str]) -> list[str]:
    """A Gauss-Seidel order from the connection graph.

    ``names`` come ranked (Fig. 4 order first, then as declared); ``edges`` are (source, target)
    FMU pairs; ``feedthrough`` the FMUs whose outputs depend directly on their inputs. FMUs without
    connected inputs (pure sources such as the process) go first, the other FMUs whose outputs depend
    only on their state follow in rank, and each feedthrough FMU comes right after the first FMU
    that feeds it, so it is evaluated with that FMU's newest outputs.
    """
    fed = {target for _, target in edges}
    pending = [n for n in names if n in fed and n in feedthrough]
    order: list[str] = []

    def place(fmu: str) -> None:
        order.append(fmu)
        for follower in [f for f in pending if (fmu, f) in edges]:
            if follower in pending:
                pending.remove(follower)
                place(follower)

    for fmu in [n for n in names if n not in fed] + [n for n in names if n in fed and n not in feedthrough]:
        place(fmu)
    return order + pending


def exchange_order(names: list[str], edges: set[tuple[str, str]], feedthrough: set[str]) -> list[str]:
    """FMUs in an order where each feedthrough FMU follows the feedthrough FMUs feeding it.

    Exchanging in this order gives every feedthrough FMU its inputs before its outputs are read.
    Raises ValueError for an algebraic loop (feedthrough FMUs feeding each other in a circle).
    """
    order: list[str] = []

    def visit(fmu: str, path: tuple[str, ...]) -> None:
        if fmu in order:
            return
        if fmu in path:
            loop = " -> ".join((*path[path.index(fmu):], fmu))
            raise ValueError(f"algebraic loop through direct feedthrough: {loop}")
        for source in names:
            if source in feedthrough and (source, fmu) in edges:
                visit(source, (*path, fmu))
        order.append(fmu)

    for fmu in names:
        if fmu in feedthrough:
            visit(fmu, ())
    return order + [n for n in names if n not in feedthrough]


class StepController:
    """PI control of the communication step from the power bonds' energy residual (ECCO-like).

    Per step, bond b leaves the energy residual e_b = |P_coupling,b - P_side,b| h unaccounted. The
    error estimate is the root mean square of e_b / (tolerance + rel_tolerance * E_b), E_b the energy
    the bond exchanged in the step; the next step is h * safety * err^-(i_gain + p_gain) *
    err_prev^p_gain, its change limited to [min_factor, max_factor] and its size to
    [min_step, max_step]. Steps are not rejected (as in ECCO), so no rollback is needed.
    """

    def __init__(self, options: "Adaptive"):
        self.options = options
        self.previous_error = 0.0

    def next_step(self, h: float, residual_power: np.ndarray, exchanged_power: np.ndarray) -> float:
        o = self.options
        if residual_power.size == 0:
            return h
        scaled = np.abs(residual_power) * h / (o.tolerance + o.rel_tolerance * np.abs(exchanged_power) * h)
        error = float(math.sqrt(np.mean(scaled ** 2)))
        if error == 0.0 or self.previous_error == 0.0:
            self.previous_error = error
            return h
        factor = o.safety * error ** -(o.i_gain + o.p_gain) * self.previous_error ** o.p_gain
        self.previous_error = error
        factor = min(max(factor, o.min_factor), o.max_factor)
        return min(max(h * factor, o.min_step), o.max_step)
