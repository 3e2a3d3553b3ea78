"""Running a bound scenario: FMU instances, initialization, the run loop, statistics.

:class:`Network` holds the instances and their connections in a form cheap to exchange every step: all
inputs fed by connections or tables live in one float64 array, grouped per FMU, and every connection
reads its source straight into its slice of that array (one FMI call per connection, one per FMU to
set its inputs). The algorithms of :mod:`master.cosim.algorithms` drive it.

:func:`run` initializes (parameters, initialization mode, initial copies such as the exoskeleton's
handle pose from the human's hand, a consistent exchange, exit), steps to the stop time, records at
the recording interval into preallocated arrays and returns a :class:`master.cosim.results.Result`, also
when an FMU fails, a value turns non-finite or the run is interrupted (then with the rows so far).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from master.cosim import algorithms, native_loop, results
from master.fmu.instance import FmuError, Instance, MessageLog, RealPort
from master.cosim.scenario import Port, Scenario, System, TableInput, Wire
from master.errors import RunFailure


class SimulationError(RunFailure):
    """A run that stopped early: an FMU failed or a value turned non-finite."""


# ---- the network of instances ----------------------------------------------------------------

@dataclass
class _Fetch:
    wire: Wire
    port: RealPort          # source output -> its slice of Network.inputs
    where: slice
    seen: int = -1          # the source's version when last read


class Network:
    """The instances of a system with every fed input in one array (:attr:`inputs`).

    Each FMU has a version that changes whenever its outputs may have changed (it stepped, was
    rolled back, or, feeding through, got new inputs); a connection is read again only when its
    source's version moved on, so Gauss-Seidel's re-evaluations cost no redundant FMI calls.
    """

    def __init__(self, system: System, instances: dict[str, Instance]):
        self.system = system
        self.instances = instances
        self.names = list(instances)
        layout = self._layout(system)
        self.inputs = np.zeros(sum(e.target.variable.size for es in layout.values() for e in es))
        self._deliver: dict[str, RealPort] = {}
        self._fetch: dict[str, list[_Fetch]] = {n: [] for n in self.names}
        self._tables: list[tuple[TableInput, np.ndarray]] = []
        offset = 0
        for fmu, entries in layout.items():
            begin = offset
            for entry in entries:
                size = entry.target.variable.size
                where = slice(offset, offset + size)
                if isinstance(entry, Wire):
                    source = instances[entry.source.fmu]
                    self._fetch[fmu].append(_Fetch(entry, source.real_port(
                        entry.source.variable.vrs, self.inputs[where]), where))
                else:
                    self._tables.append((entry, self.inputs[where]))
                offset += size
            vrs = [vr for e in entries for vr in e.target.variable.vrs]
            self._deliver[fmu] = instances[fmu].real_port(vrs, self.inputs[begin:offset])
        self._feedthrough = system.feedthrough
        self._exchange_order = system.exchange_order
        self._plans = {fmu: self._plan(fmu) for fmu in self.names}
        self._version = {n: 0 for n in self.names}
        self._tables_due: set[str] = set()
        self.bonds = [_BondMeter(b.force, b.velocity, b.applied, self) for b in system.bonds]
        self.bond_residual = [0.0] * len(self.bonds)   # W, coupling side minus receiving side
        self.bond_exchanged = [0.0] * len(self.bonds)  # W, as the coupling computed it
        self.step_time = {n: 0.0 for n in self.names}

    @staticmethod
    def _layout(system: System) -> dict[str, list]:
        """Fed inputs per target FMU (connections, then tables), FMUs in scenario order."""
        layout: dict[str, list] = {n: [] for n in system.interfaces}
        for wire in system.wires:
            layout[wire.target.fmu].append(wire)
        for table in system.tables:
            layout[table.target.fmu].append(table)
        return {fmu: entries for fmu, entries in layout.items() if entries}

    def _sources(self, fmu: str) -> list[str]:
        return list(dict.fromkeys(f.wire.source.fmu for f in self._fetch[fmu]))

    def _plan(self, fmu: str) -> list[str]:
        """FMUs to feed, in order, so that ``fmu``'s inputs reflect its sources' newest outputs."""
        needed: set[str] = set()

        def need(target: str) -> None:
            for source in self._sources(target):
                if source in self._feedthrough and source not in needed:
                    needed.add(source)
                    need(source)

        need(fmu)
        return [n for n in self._exchange_order if n in needed] + [fmu]

    # -- exchange --

    def _fetch_into(self, fmu: str) -> bool:
        """Read the connections into ``fmu`` whose source changed; True if any was read."""
        version = self._version
        fetched = False
        for f in self._fetch[fmu]:
            v = version[f.wire.source.fmu]
            if v != f.seen:
                f.port.get()
                f.seen = v
                fetched = True
        return fetched

    def _deliver_to(self, fmu: str) -> None:
        port = self._deliver.get(fmu)
        if port is not None:
            port.set()
            self._tables_due.discard(fmu)
            if fmu in self._feedthrough:
                self._version[fmu] += 1

    def feed(self, fmu: str) -> None:
        """Gauss-Seidel: bring ``fmu``'s inputs up to date (re-evaluating feedthrough sources)."""
        for target in self._plans[fmu]:
            if self._fetch_into(target) or target in self._tables_due:
                self._deliver_to(target)

    def feed_calls(self, fmu: str) -> list[tuple[str, RealPort]]:
        """The calls :meth:`feed` makes when every source has changed: ("get", port) reads a
        connection, ("set", port) sends an FMU its inputs, in order (for a loop outside Python)."""
        calls: list[tuple[str, RealPort]] = []
        for target in self._plans[fmu]:
            calls += [("get", f.port) for f in self._fetch[target]]
            if target in self._deliver:
                calls.append(("set", self._deliver[target]))
        return calls

    @property
    def tables(self) -> list[tuple[TableInput, np.ndarray]]:
        """Every table input with the slice of :attr:`inputs` it feeds."""
        return self._tables

    def fetch_all(self) -> None:
        """Jacobi: read every connection's source as it is now, deliver nothing yet."""
        for fmu in self.names:
            self._fetch_into(fmu)

    def deliver_all(self) -> None:
        for fmu in self.names:
            self._deliver_to(fmu)

    def exchange(self) -> None:
        """A consistent exchange: feedthrough FMUs get their inputs before their outputs are read."""
        for fmu in self._exchange_order:
            self._fetch_into(fmu)
            self._deliver_to(fmu)

    def apply_tables(self, t: float) -> None:
        for table, target in self._tables:
            target[:] = interpolate(table, t)
            self._tables_due.add(table.target.fmu)

    # -- stepping --

    def step(self, fmu: str, t: float, h: float, final: bool) -> None:
        begin = time.perf_counter()
        self.instances[fmu].do_step(t, h, final)
        self.step_time[fmu] += time.perf_counter() - begin
        self._version[fmu] += 1

    def save_states(self) -> None:
        for instance in self.instances.values():
            instance.save_state()

    def restore_states(self) -> None:
        for name, instance in self.instances.items():
            instance.restore_state()
            self._version[name] += 1

    def outputs_changed(self) -> None:
        """Every FMU's outputs may have changed (e.g. on leaving initialization mode)."""
        for name in self.names:
            self._version[name] += 1

    def measure_bonds(self) -> None:
        """Power residual of every bond, from the values the FMUs hold after a step."""
        for i, bond in enumerate(self.bonds):
            self.bond_exchanged[i], self.bond_residual[i] = bond.measure()

    def slice_of(self, wire: Wire) -> slice:
        """Where a connection's value sits in :attr:`inputs`."""
        return next(f.where for f in self._fetch[wire.target.fmu] if f.wire is wire)

    def non_finite_input(self) -> str | None:
        """The first connection or table whose value is not finite, described, or None."""
        if np.isfinite(self.inputs).all():
            return None
        for fmu in self.names:
            for f in self._fetch[fmu]:
                bad = np.flatnonzero(~np.isfinite(self.inputs[f.where]))
                if bad.size:
                    element = f.wire.source.variable.element_names()[bad[0]]
                    return f"{f.wire.source.fmu}.{element} = {self.inputs[f.where][bad[0]]} " \
                           f"(fed to {f.wire.target})"
        return "a table input"


class _BondMeter:
    """Reads the two sides of one power bond: P_coupling = F_out · v_held, P_side = F_side · v_out,
    F_side the wrench the side applied (its ``applied`` output) or else the one it was given."""

    def __init__(self, force: Wire, velocity: Wire, applied: Port | None, network: Network):
        self.force_out = np.zeros(force.source.variable.size)
        self.velocity_out = np.zeros(velocity.source.variable.size)
        self.force_port = network.instances[force.source.fmu].real_port(
            force.source.variable.vrs, self.force_out)
        self.velocity_port = network.instances[velocity.source.fmu].real_port(
            velocity.source.variable.vrs, self.velocity_out)
        self.velocity_held = network.inputs[network.slice_of(velocity)]
        self.applied_port = None
        if applied is None:
            self.force_held = network.inputs[network.slice_of(force)]
        else:
            self.force_held = np.zeros(applied.variable.size)
            self.applied_port = network.instances[applied.fmu].real_port(
                applied.variable.vrs, self.force_held)

    def ports(self) -> list:
        """The outputs a measurement reads."""
        return [self.force_port, self.velocity_port] + ([self.applied_port] if self.applied_port else [])

    def measure(self) -> tuple[float, float]:
        for port in self.ports():
            port.get()
        coupling = float(self.force_out @ self.velocity_held)
        side = float(self.force_held @ self.velocity_out)
        return coupling, coupling - side


def interpolate(table: TableInput, t: float) -> np.ndarray:
    """A table's value at t: linear or held between rows, the end rows held outside the table."""
    times = table.times
    i = int(np.searchsorted(times, t, side="right"))
    if i == 0:
        return table.values[0]
    if i == len(times):
        return table.values[-1]
    if table.interpolation == "hold":
        return table.values[i - 1]
    w = (t - times[i - 1]) / (times[i] - times[i - 1])
    return table.values[i - 1] + w * (table.values[i] - table.values[i - 1])


# ---- recording -------------------------------------------------------------------------------

MASTER_COLUMNS = ("master.step", "master.iterations", "master.energy_residual")
_FIRST_BOND = 1 + len(MASTER_COLUMNS)  # column of the first power residual, after time
_PREALLOCATED_VALUES = 1 << 23          # 64 MB of float64


class Recorder:
    """Rows of recorded values in a preallocated array (grown only for adaptive steps or very long
    runs)."""

    def __init__(self, network: Network, record: list[Port], rows: int):
        self.network = network
        self.columns = ["time", *MASTER_COLUMNS,
                        *[f"master.power_residual.{b.label}" for b in network.system.bonds]]
        self._master_width = len(self.columns)
        self._reals: list[tuple[RealPort, slice]] = []
        self._others: list[tuple[Instance, Port, slice]] = []
        by_fmu: dict[str, list[Port]] = {}
        for port in record:
            by_fmu.setdefault(port.fmu, []).append(port)
        for fmu, ports in by_fmu.items():
            reals = [p for p in ports if p.variable.type == "Real"]
            if reals:
                begin = len(self.columns)
                self.columns += [f"{fmu}.{n}" for p in reals for n in p.variable.element_names()]
                vrs = [vr for p in reals for vr in p.variable.vrs]
                staging = np.zeros(len(vrs))
                self._reals.append((network.instances[fmu].real_port(vrs, staging),
                                    slice(begin, len(self.columns))))
            for p in ports:
                if p.variable.type != "Real":
                    begin = len(self.columns)
                    self.columns += [f"{fmu}.{n}" for n in p.variable.element_names()]
                    self._others.append((network.instances[fmu], p, slice(begin, len(self.columns))))
        # All expected rows at once, unless that is large: then a block that doubles when full.
        first = min(max(rows, 1), max(1024, _PREALLOCATED_VALUES // len(self.columns)))
        self.data = np.full((first, len(self.columns)), np.nan)
        self.count = 0

    def sources(self) -> list[RealPort | tuple[Instance, Port]]:
        """What each row reads after the master's columns, in column order: a port of an FMU's
        Real values, or an (instance, port) of any other type."""
        columns = [(where.start, port) for port, where in self._reals]
        columns += [(where.start, (instance, port)) for instance, port, where in self._others]
        return [source for _, source in sorted(columns, key=lambda column: column[0])]

    def grow(self) -> None:
        """Double the rows available."""
        self.data = np.vstack([self.data, np.full_like(self.data, np.nan)])

    def record(self, t: float, h: float, iterations: int, energy_residual: float) -> None:
        if self.count == len(self.data):
            self.grow()
        row = self.data[self.count]
        row[0:_FIRST_BOND] = (t, h, iterations, energy_residual)
        row[_FIRST_BOND:self._master_width] = self.network.bond_residual
        for port, where in self._reals:
            port.get()
            row[where] = port.buffer
        for instance, port, where in self._others:
            row[where] = instance.get_values(port.variable)
        self.count += 1
        self.check_row(self.count - 1)

    def check_row(self, index: int) -> None:
        """Raise SimulationError if a recorded value of row ``index`` is not finite."""
        values = self.data[index, self._master_width:]
        if not np.isfinite(values).all():
            bad = self._master_width + int(np.flatnonzero(~np.isfinite(values))[0])
            raise SimulationError(f"{self.columns[bad]} = {self.data[index, bad]} at t = "
                                  f"{self.data[index, 0]:.9g} s: the simulation diverged")

    def frame(self):
        return results.frame(self.columns, self.data[:self.count])


# ---- statistics ------------------------------------------------------------------------------

@dataclass
class Statistics:
    """What a run did and what it cost."""

    steps: int = 0
    rollbacks: int = 0
    iterations_total: int = 0
    iterations_max: int = 0
    unconverged_steps: int = 0
    step_min: float = math.inf
    step_max: float = 0.0
    energy_residual: float = 0.0          # J, sum over steps and bonds of residual power * h
    energy_residual_abs: float = 0.0      # J, the same with absolute values
    power_residual_max: float = 0.0       # W, largest |residual| of any bond in any step
    wall_time: float = 0.0                # s, whole run including initialization
    fmu_time: dict[str, float] = field(default_factory=dict)  # s in doStep, per FMU
    simulated_time: float = 0.0
    loop: str = "python"                  # the run loop: "native" (C) or "python"

    def as_dict(self) -> dict:
        master = self.wall_time - sum(self.fmu_time.values())
        return {**self.__dict__, "master_time": master,
                "real_time_factor": self.simulated_time / self.wall_time if self.wall_time else None,
                "step_min": None if self.steps == 0 else self.step_min}


# ---- the run ---------------------------------------------------------------------------------

Progress = Callable[[float], None]


def instantiate(system: System, messages: MessageLog, instances: dict[str, Instance]) -> None:
    """Instantiate every FMU of the system into ``instances``, which fills as it goes, so that the
    caller can free the ones created before a failure."""
    for name, iface in system.interfaces.items():
        instances[name] = Instance(name, iface, messages)
        instances[name].instantiate()


def run(system: System, progress: Progress | None = None) -> results.Result:
    """Simulate a bound scenario; returns its result, also a partial one on failure or Ctrl-C."""
    if system.scenario.algorithm.native:
        native_loop.library()  # compiled on first use, like the FMUs: a build, not part of the run
    started = time.perf_counter()
    messages = MessageLog()
    instances: dict[str, Instance] = {}
    stats = Statistics()
    status, message = "completed", ""
    network: Network | None = None
    recorder: Recorder | None = None
    try:
        instantiate(system, messages, instances)
        network = Network(system, instances)
        initialize(system, network)
        recorder = Recorder(network, system.record, _expected_rows(system))
        _loop(system, network, recorder, stats, progress)
    except KeyboardInterrupt:
        status, message = "interrupted", "interrupted by the user"
    except (FmuError, SimulationError) as error:
        status, message = "failed", str(error)
    finally:
        for instance in instances.values():
            instance.close()
    stats.wall_time = time.perf_counter() - started
    stats.fmu_time = dict(network.step_time) if network else {}
    frame = recorder.frame() if recorder else results.frame(["time"], np.zeros((0, 1)))
    if status != "completed" and len(frame):
        message += f" (results up to t = {frame['time'].iloc[-1]:.9g} s)"
    return results.Result(frame=frame, scenario=system.scenario,
                          fmus={n: i.identity() for n, i in system.interfaces.items()},
                          statistics=stats.as_dict(), status=status, message=message)


def initialize(system: System, network: Network) -> None:
    """Parameters, initialization mode, initial copies, a consistent exchange, exit."""
    _enter_initialization(system, network.instances)
    _copy_initial_values(system, network.instances)
    network.apply_tables(system.scenario.start)
    network.exchange()
    for instance in network.instances.values():
        instance.exit_initialization()
    # Leaving initialization moves outputs (the exoskeleton's handle to the hand): exchange anew.
    network.outputs_changed()
    network.exchange()
    bad = network.non_finite_input()
    if bad:
        raise SimulationError(f"{bad} at initialization (t = {system.scenario.start:.9g} s)")


def _enter_initialization(system: System, instances: dict[str, Instance]) -> None:
    s = system.scenario
    for setting in system.settings:
        instances[setting.port.fmu].set_values(setting.port.variable, setting.values)
    for instance in instances.values():
        instance.setup(s.start, s.stop)
        instance.enter_initialization()


def _copy_initial_values(system: System, instances: dict[str, Instance]) -> list[list]:
    """Apply the initial copies in order (a later copy sees an earlier one); returns the values."""
    copied = []
    for copy in system.copies:
        if copy.enable is not None:
            instances[copy.enable.fmu].set_values(copy.enable.variable, [True])
        value = instances[copy.source.fmu].get_values(copy.source.variable)
        instances[copy.target.fmu].set_values(copy.target.variable, value)
        copied.append(value)
    return copied


def initial_copy_values(system: System) -> list[list]:
    """The values the initialization copies, found by instantiating and initializing the FMUs."""
    messages = MessageLog()
    instances: dict[str, Instance] = {}
    try:
        instantiate(system, messages, instances)
        _enter_initialization(system, instances)
        return _copy_initial_values(system, instances)
    finally:
        for instance in instances.values():
            instance.close()


def _expected_rows(system: System) -> int:
    s = system.scenario
    if s.algorithm.adaptive is not None:
        return 1024
    interval = s.record.interval or s.step
    return int(math.ceil((s.stop - s.start) / max(interval, s.step) - 1e-9)) + 2


def steps_total(s: Scenario) -> int:
    """The number of fixed steps from start to stop (the last one may be shorter)."""
    return int(math.ceil((s.stop - s.start) / s.step - 1e-9))


def _loop(system: System, network: Network, recorder: Recorder, stats: Statistics,
          progress: Progress | None) -> None:
    if native_loop.applies(system):
        stats.loop = "native"
        native_loop.run(system, network, recorder, stats, progress)
        return
    s = system.scenario
    stepper = algorithms.make(s.algorithm, system.order)
    controller = algorithms.StepController(s.algorithm.adaptive) if s.algorithm.adaptive else None
    interval = s.record.interval or 0.0
    # Fixed steps land on t_k = start + k h exactly (no accumulated rounding), as libcosim's do.
    total = steps_total(s)
    tiny = 1e-9 * s.step
    t, h, k = s.start, s.step, 0
    recorder.record(t, 0.0, 0, 0.0)
    next_record = s.start + interval
    last_report = time.perf_counter()
    while (k < total) if controller is None else (t < s.stop - tiny):
        h_k = min(h, s.stop - t)
        iterations = stepper.step(network, t, h_k)
        k += 1
        t = s.start + k * s.step if controller is None else t + h_k
        if t > s.stop - tiny:
            t = s.stop
        _account(stats, network, h_k, iterations, stepper)
        bad = network.non_finite_input()
        if bad:
            raise SimulationError(f"{bad} in the step to t = {t:.9g} s: the simulation diverged")
        if t >= next_record - tiny or t == s.stop:
            recorder.record(t, h_k, iterations, stats.energy_residual)
            if interval:
                next_record = s.start + interval * (math.floor((t - s.start) / interval + 1e-9) + 1)
        if controller is not None:
            h = controller.next_step(h_k, np.array(network.bond_residual),
                                     np.array(network.bond_exchanged))
        if progress is not None and time.perf_counter() - last_report > 0.2:
            progress(t)
            last_report = time.perf_counter()
    stats.unconverged_steps = stepper.unconverged_steps
    if progress is not None:
        progress(t)


def _account(stats: Statistics, network: Network, h: float, iterations: int, stepper) -> None:
    stats.steps += 1
    stats.simulated_time += h
    stats.iterations_total += iterations
    stats.iterations_max = max(stats.iterations_max, iterations)
    if stepper.rolls_back:
        stats.rollbacks += iterations - 1
    stats.step_min = min(stats.step_min, h)
    stats.step_max = max(stats.step_max, h)
    for residual in network.bond_residual:
        stats.energy_residual += residual * h
        stats.energy_residual_abs += abs(residual) * h
        stats.power_residual_max = max(stats.power_residual_max, abs(residual))
