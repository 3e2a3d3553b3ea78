"""The instances of a system and their connections, in a form cheap to exchange every step.

All inputs fed by connections or tables live in one float64 array (:attr:`Network.inputs`), grouped
per FMU: every connection reads its source straight into its slice of that array (one FMI call per
connection, :attr:`Feed.fetch`) and each FMU gets all its fed inputs in one call (its deliver port).
Algorithms describe a step in these calls (:mod:`master.cosim.schedule`); executors make them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

import master.kernels as kernels
from master.cosim.system import Bond, System, TableInput, Wire
from master.fmu.instance import Instance, IntegerPort, RealPort


@dataclass
class Feed:
    """A connection bound to its slice of :attr:`Network.inputs`."""

    wire: Wire
    fetch: RealPort         # reads the source output into the slice, transformed as the wire says
    where: slice


class TableFeed:
    """A table input bound to its slice of :attr:`Network.inputs`; its value at a time is computed
    by native.c's operation (:class:`master.kernels.TableKernel`) in both executors."""

    def __init__(self, table: TableInput, target: np.ndarray):
        self.table = table
        self.target = target            # the slice it writes
        self.kernel = kernels.TableKernel(kernels.library(), table.times, table.values,
                                          table.interpolation == "hold", target)
        self.apply = self.kernel.apply  # (t): write the table's value at t into the slice


class ValuePort:
    """A connection of an Integer, Boolean, String or Enumeration variable: :meth:`get` reads its
    source output, :meth:`set` writes it to its target input. Schedules use it like a
    :class:`~master.fmu.instance.RealPort` (GET, SET). Integer, Boolean and Enumeration values pass
    through one C int buffer read by ``source`` and written by ``target`` (two
    :class:`~master.fmu.instance.IntegerPort`, which the C executor calls as well); Strings, and
    every type where an end is an FMI 3.0 FMU (whose Booleans and Enumerations are no C int), go
    through :attr:`value` here (the C executor keeps copies of its own, master.cosim.native)."""

    def __init__(self, wire: Wire, instances: dict[str, Instance]):
        self.wire = wire
        self._instances = instances[wire.source.fmu], instances[wire.target.fmu]
        self.value = wire.target.variable.start
        self.source = self.target = None
        fmi3 = any(instance.interface.fmi3 for instance in self._instances)
        if wire.target.variable.type != "String" and not fmi3:
            self.source = IntegerPort(self._instances[0], wire.source.variable)
            self.target = IntegerPort(self._instances[1], wire.target.variable, self.source.values)

    def get(self) -> None:
        if self.source is not None:
            self.source.get()
        else:
            self.value = self._instances[0].get_values(self.wire.source.variable)

    def set(self) -> None:
        if self.target is not None:
            self.target.set()
        else:
            self._instances[1].set_values(self.wire.target.variable, self.value)


class BondMeter:
    """The buffers of one power bond's two sides: P_coupling = F_out · v_held, P_side =
    F_side · v_out, F_out the wrench the coupling exerts (its ``exerted`` output) or else the one
    it sends, F_side the wrench the side applied (its ``applied`` output) or else the one it was
    given. Its :meth:`ports` read the outputs after a step; native.c's ``bonds_power``
    (:class:`master.kernels.BondPower`) computes the power from the buffers."""

    def __init__(self, bond: Bond, network: "Network"):
        self.bond = bond
        exerted = bond.exerted or bond.force.source
        self.force_out = np.zeros(exerted.variable.size)
        self.velocity_out = np.zeros(bond.velocity.source.variable.size)
        self.force_port = network.instances[exerted.fmu].real_port(exerted.variable.vrs,
                                                                   self.force_out)
        self.velocity_port = network.instances[bond.velocity.source.fmu].real_port(
            bond.velocity.source.variable.vrs, self.velocity_out)
        self.velocity_held = network.inputs[network.slice_of(bond.velocity)]
        self.applied_port = None
        if bond.applied is None:
            self.force_held = network.inputs[network.slice_of(bond.force)]
        else:
            self.force_held = np.zeros(bond.applied.variable.size)
            self.applied_port = network.instances[bond.applied.fmu].real_port(
                bond.applied.variable.vrs, self.force_held)

    def ports(self) -> list[RealPort]:
        """The outputs a measurement reads."""
        return [self.force_port, self.velocity_port] + ([self.applied_port] if self.applied_port else [])

    def buffers(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(force_out, velocity_out, force_held, velocity_held), as kernels.BondPower takes them."""
        return self.force_out, self.velocity_out, self.force_held, self.velocity_held


class Network:
    """The instances of a system with every fed input in one array (:attr:`inputs`)."""

    def __init__(self, system: System, instances: dict[str, Instance]):
        self.system = system
        self.instances = instances
        self.names = list(instances)
        layout = self._layout(system)
        self.inputs = np.zeros(sum(e.target.variable.size for es in layout.values() for e in es))
        self.feeds: dict[str, list[Feed]] = {n: [] for n in self.names}
        self.deliver: dict[str, RealPort] = {}
        self.tables: list[TableFeed] = []
        offset = 0
        for fmu, entries in layout.items():
            begin = offset
            for entry in entries:
                where = slice(offset, offset + entry.target.variable.size)
                if isinstance(entry, Wire):
                    source = instances[entry.source.fmu]
                    self.feeds[fmu].append(Feed(entry, source.real_port(
                        entry.source.variable.vrs, self.inputs[where], entry.factor,
                        entry.offset), where))
                else:
                    self.tables.append(TableFeed(entry, self.inputs[where]))
                offset = where.stop
            vrs = [vr for e in entries for vr in e.target.variable.vrs]
            self.deliver[fmu] = instances[fmu].real_port(vrs, self.inputs[begin:offset])
        self.values: dict[str, list[ValuePort]] = {n: [] for n in self.names}
        for wire in system.wires:
            if wire.target.variable.type != "Real":
                self.values[wire.target.fmu].append(ValuePort(wire, instances))
        self.bonds = [BondMeter(b, self) for b in system.bonds]
        self.bond_reads = [port for bond in self.bonds for port in bond.ports()]
        self.bond_power = kernels.BondPower(kernels.library(), [b.buffers() for b in self.bonds])
        self.bond_residual = self.bond_power.residual    # W, coupling side minus receiving side
        self.bond_exchanged = self.bond_power.exchanged  # W, as the coupling computed it
        self.step_time = {n: 0.0 for n in self.names}

    @staticmethod
    def _layout(system: System) -> dict[str, list]:
        """Fed inputs per target FMU (connections, then tables), FMUs in scenario order."""
        layout: dict[str, list] = {n: [] for n in system.interfaces}
        for wire in system.wires:
            if wire.target.variable.type == "Real":
                layout[wire.target.fmu].append(wire)
        for table in system.tables:
            layout[table.target.fmu].append(table)
        return {fmu: entries for fmu, entries in layout.items() if entries}

    # -- the calls of an exchange --

    def feed_plan(self, fmu: str) -> list[str]:
        """FMUs to feed, in order, so that ``fmu``'s inputs reflect its sources' newest outputs:
        its feedthrough sources (and theirs) first, in exchange order, then ``fmu``."""
        needed: set[str] = set()

        def need(target: str) -> None:
            for wire in self.system.wires:
                source = wire.source.fmu
                if wire.target.fmu == target and source in self.system.feedthrough \
                        and source not in needed:
                    needed.add(source)
                    need(source)

        need(fmu)
        return [n for n in self.system.exchange_order if n in needed] + [fmu]

    def fetch_ports(self, fmu: str) -> list[RealPort | ValuePort]:
        """The reads of the connections into ``fmu``."""
        return [feed.fetch for feed in self.feeds[fmu]] + self.values[fmu]

    def deliver_ports(self, fmu: str) -> list[RealPort | ValuePort]:
        """The writes that send ``fmu`` its fed inputs: every Real one in one call, each other
        connection in its own."""
        return ([self.deliver[fmu]] if fmu in self.deliver else []) + self.values[fmu]

    # -- exchanging outside a schedule (initialization, iteration) --

    def exchange(self) -> None:
        """A consistent exchange: feedthrough FMUs get their inputs before their outputs are read."""
        for fmu in self.system.exchange_order:
            for port in self.fetch_ports(fmu):
                port.get()
            for port in self.deliver_ports(fmu):
                port.set()

    def deliver_all(self) -> None:
        for fmu in self.names:
            for port in self.deliver_ports(fmu):
                port.set()

    def apply_tables(self, t: float) -> None:
        for feed in self.tables:
            feed.apply(t)

    # -- stepping --

    def step(self, fmu: str, t: float, h: float, final: bool) -> None:
        begin = time.perf_counter()
        self.instances[fmu].do_step(t, h, final)
        self.step_time[fmu] += time.perf_counter() - begin

    def save_states(self) -> None:
        for instance in self.instances.values():
            instance.save_state()

    def restore_states(self) -> None:
        for instance in self.instances.values():
            instance.restore_state()

    def measure_bonds(self) -> None:
        """Power residual of every bond, from the values the FMUs hold after a step."""
        for port in self.bond_reads:
            port.get()
        self.bond_power.measure()

    def slice_of(self, wire: Wire) -> slice:
        """Where a connection's value sits in :attr:`inputs`."""
        return next(f.where for f in self.feeds[wire.target.fmu] if f.wire is wire)

    def non_finite_input(self) -> str | None:
        """The first connection or table whose value is not finite, described, or None."""
        if np.isfinite(self.inputs).all():
            return None
        for feeds in self.feeds.values():
            for f in feeds:
                bad = np.flatnonzero(~np.isfinite(self.inputs[f.where]))
                if bad.size:
                    element = f.wire.source.variable.element_names()[bad[0]]
                    return f"{f.wire.source.fmu}.{element} = {self.inputs[f.where][bad[0]]} " \
                           f"(fed to {f.wire.target})"
        return "a table input"
