"""Recording: the rows of recorded values of a run, in a preallocated array.

Each row holds the time, the master's own columns (:data:`MASTER_COLUMNS`, then one power residual
per bond) and the recorded variables' elements (column names as in :mod:`master.cosim.results`).
The Python executor calls :meth:`Recorder.record`; the C executor writes the same rows itself into
:attr:`Recorder.data`.
"""

from __future__ import annotations

import numpy as np

from master.cosim import results
from master.cosim.binding import Port
from master.cosim.network import Network
from master.errors import RunFailure
from master.fmu.instance import Instance, RealPort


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
            raise RunFailure(f"{self.columns[bad]} = {self.data[index, bad]} at t = "
                                  f"{self.data[index, 0]:.9g} s: the simulation diverged")

    def frame(self):
        return results.frame(self.columns, self.data[:self.count])


