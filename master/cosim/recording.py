"""Recording: the rows of recorded values of a run, in one chunk of fixed size at a time.

Each row holds the time, the master's own columns (:data:`MASTER_COLUMNS`, then one power residual
per bond) and the recorded variables' elements (column names as in :mod:`master.cosim.results`).
The Python executor calls :meth:`Recorder.record`; the C executor writes the same rows itself into
:attr:`Recorder.data` and returns when it is full. Both write a row's master columns with native.c's
``row_write`` and read its FMI 2.0 FMUs' recorded values with its ``row_read`` (an FMI 3.0 FMU's
are read in Python: native.c makes FMI 2.0 calls only). A full chunk goes to the recorder's
``sink`` (a
result file being written, :class:`master.cosim.results.ResultFile`) or, without one, is kept in
memory; either way the chunk's array is reused, so a run's memory does not grow with its length
when it streams. Each new row is checked (finite values, the scenario's ``limits``) before its chunk
leaves.

String and Binary variables are recorded as text columns after the numbers (:attr:`Recorder.texts`),
gathered from the instances by :meth:`Recorder.record`: only the Python executor records them
(:func:`master.cosim.native.applies`), so the C executor's rows stay numbers alone.
"""

from __future__ import annotations

import ctypes
import math
from typing import Callable

import numpy as np

import master.kernels as kernels
from master.cosim import results
from master.cosim.system import Port
from master.cosim.network import Network
from master.cosim.scenario import Limits
from master.errors import RunFailure
from master.fmu.instance import Instance, IntegerPort, RealPort

MASTER_COLUMNS = ("master.step", "master.iterations", "master.energy_residual")
_ENERGY = len(MASTER_COLUMNS)           # column of the cumulative energy residual, after time
CHUNK_VALUES = 1 << 20                  # numbers in one chunk: 8 MB of float64
TEXT_TYPES = ("String", "Binary")       # recorded as text columns, not as numbers


def width(network_bonds: int, record: list[Port]) -> int:
    """The number of columns of a run's rows."""
    return 1 + len(MASTER_COLUMNS) + network_bonds + sum(p.variable.size for p in record)


class Recorder:
    """Rows of recorded values, a chunk at a time (see the module's docstring).

    ==========  ==================================================================================
    network     the run's network (instances, bonds)
    record      the ports to record, in order
    rows        the rows the run is expected to record (the chunk is no larger)
    limits      the scenario's plausible band (``limits:``), checked on every row
    sink        called with each full chunk's rows (a 2-D array to copy or write) and its text
                cells (a list per row, in the order of :attr:`texts`; empty lists without text
                columns); None: keep the rows in memory for :meth:`frame`
    ==========  ==================================================================================
    """

    def __init__(self, network: Network, record: list[Port], rows: int,
                 limits: Limits | None = None, sink: Callable[[np.ndarray], None] | None = None):
        self.network = network
        self.columns = ["time", *MASTER_COLUMNS,
                        *[f"master.power_residual.{b.label}" for b in network.system.bonds]]
        self._master_width = len(self.columns)
        sources: list[tuple[int, RealPort | IntegerPort | Read]] = []  # (column, source)
        self.texts: dict[str, str] = {}   # the text columns after the numbers: their types
        self._text_ports: list[tuple[Instance, Port]] = []
        by_fmu: dict[str, list[Port]] = {}
        for port in record:
            by_fmu.setdefault(port.fmu, []).append(port)
        for fmu, ports in by_fmu.items():
            instance = network.instances[fmu]
            fmi3 = instance.interface.fmi3
            reals = [p for p in ports if p.variable.type == "Real"]
            if reals:
                begin = len(self.columns)
                self.columns += [f"{fmu}.{n}" for p in reals for n in p.variable.element_names()]
                vrs = [vr for p in reals for vr in p.variable.vrs]
                staging = np.zeros(sum(p.variable.size for p in reals))
                real_port = instance.real_port(vrs, staging)
                where = slice(begin, len(self.columns))
                sources.append((begin, _Fmi3RealsRead(real_port, where) if fmi3 else real_port))
            for p in ports:
                if p.variable.type in TEXT_TYPES:
                    self.texts |= {f"{fmu}.{n}": p.variable.type
                                   for n in p.variable.element_names()}
                    self._text_ports.append((instance, p))
                elif p.variable.type != "Real":
                    begin = len(self.columns)
                    self.columns += [f"{fmu}.{n}" for n in p.variable.element_names()]
                    where = slice(begin, len(self.columns))
                    sources.append((begin, _Fmi3ValuesRead(instance, p, where) if fmi3
                                    else IntegerPort(instance, p.variable)))
        self._sources = [source for _, source in sources]
        capacity = min(max(rows, 1), max(1024, CHUNK_VALUES // len(self.columns)))
        self.data = np.full((capacity, len(self.columns)), np.nan)
        self._address, self._row_bytes = self.data.ctypes.data, self.data.strides[0]
        self._write = kernels.library().row_write  # the master's columns, as the C executor's
        self._reads = _reads(sources)
        self._failure = kernels.Failure()
        self.text_rows: list[list] = []   # the current chunk's text cells, a list per row
        self.count = 0           # rows in the current chunk
        self.checked = 0         # rows of the current chunk checked
        self.flushed = 0         # rows handed on in earlier chunks
        self._flushed_time = math.nan  # time of the last row handed on
        self._kept: list[np.ndarray] = []
        self._kept_texts: list[list] = []
        self.sink = sink if sink is not None else self._keep
        self._limits = self._bands(limits)
        self.warnings: list[str] = []  # the first value outside each band (action: warn)
        self._warned: set[str] = set()

    def sources(self) -> list[RealPort | IntegerPort]:
        """The ports each row reads after the master's columns, in column order, for a run of FMI
        2.0 FMUs only (the C executor reads them with the same ``row_read``)."""
        return list(self._sources)

    @property
    def rows(self) -> int:
        """The rows recorded so far."""
        return self.flushed + self.count

    @property
    def last_time(self) -> float:
        """The time of the last row recorded (NaN before the first)."""
        return float(self.data[self.count - 1, 0]) if self.count else self._flushed_time

    def flush(self) -> None:
        """Check the chunk's new rows, hand the chunk on and start an empty one."""
        self.check()
        self.finish()

    def finish(self) -> None:
        """Hand on the chunk's rows as they are (the run ended) and start an empty one; Ctrl-C
        and SIGTERM wait, so that the chunk is handed on whole and counted once."""
        with results.signals_deferred():
            if self.count:
                self.sink(self.data[:self.count], self.text_rows[:self.count])
                self._flushed_time = float(self.data[self.count - 1, 0])
            self.flushed += self.count
            self.count = self.checked = 0
            self.text_rows = []

    def _keep(self, rows: np.ndarray, texts: list[list]) -> None:
        self._kept.append(rows.copy())
        self._kept_texts += texts

    def record(self, t: float, h: float, iterations: int, energy_residual: float) -> None:
        if self.count == len(self.data):
            self.flush()
        row = self.data[self.count]
        address = self._address + self.count * self._row_bytes
        power = self.network.bond_power
        self._write(address, t, h, iterations, energy_residual, power.residual_address,
                    power.count)
        for read in self._reads:
            read(row, address, self._failure)
        if self._text_ports:
            self.text_rows.append([v for instance, port in self._text_ports
                                   for v in instance.get_values(port.variable)])
        self.count += 1
        self.check()

    def check(self) -> None:
        """Check the rows recorded since the last check: RunFailure at the first non-finite value
        or, with ``limits.action: stop``, the first value outside the plausible band."""
        new = self.data[self.checked:self.count]
        self.checked = self.count
        values = new[:, self._master_width:]
        if not np.isfinite(values).all():
            row, column = np.argwhere(~np.isfinite(values))[0]
            bad = self._master_width + int(column)
            raise RunFailure(f"{self.columns[bad]} = {new[row, bad]} at t = "
                             f"{new[row, 0]:.9g} s: the simulation diverged")
        for columns, limit, what in self._limits:
            outside = np.abs(new[:, columns]) > limit
            if not outside.any():
                continue
            row, column = np.argwhere(outside)[0]
            name = self.columns[columns[column]]
            problem = (f"{name} = {new[row, columns[column]]:.4g} at t = {new[row, 0]:.9g} s "
                       f"is outside the plausible band |{what}| <= {limit:g} (limits:)")
            if self._stop:
                raise RunFailure(problem)
            if what not in self._warned:
                self._warned.add(what)
                self.warnings.append(problem)

    def _bands(self, limits: Limits | None) -> list[tuple[np.ndarray, float, str]]:
        """(columns, limit, what) per band of the scenario's ``limits``."""
        self._stop = limits is None or limits.action == "stop"
        if limits is None:
            return []
        bands = []
        if limits.energy_residual is not None:
            bands.append((np.array([_ENERGY]), limits.energy_residual, "energy residual"))
        for name, limit in limits.variables.items():
            columns = [i for i, c in enumerate(self.columns) if c == name or
                       c.startswith(name + "[")]
            if columns:  # a variable not recorded is not checked (binding says so)
                bands.append((np.array(columns), limit, name))
        return bands

    def frame(self):
        """The rows kept in memory (a run without a sink), as a DataFrame."""
        return results.frame(self.columns, np.concatenate([*self._kept, self.data[:self.count]]),
                             self.texts, self._kept_texts + self.text_rows[:self.count])


Read = Callable[[np.ndarray, int, kernels.Failure], None]  # (row, its address, failure)


def _reads(sources: list[tuple[int, "RealPort | IntegerPort | Read"]]) -> list[Read]:
    """The reads of a row's recorded values, from (first column, source) in column order: each run
    of consecutive FMI 2.0 ports (:class:`RealPort`, :class:`IntegerPort`) one call of native.c's
    ``row_read``, the C executor's read of a row; the reads of an FMI 3.0 FMU's values as given."""
    reads: list[Read] = []
    group: list[RealPort | IntegerPort] = []
    for column, source in sources:
        if isinstance(source, (RealPort, IntegerPort)):
            if not group:
                begin = column
            group.append(source)
            continue
        if group:
            reads.append(_NativeRead(group, begin))
            group = []
        reads.append(source)
    if group:
        reads.append(_NativeRead(group, begin))
    return reads


class _NativeRead:
    """Consecutive FMI 2.0 ports of a row read by native.c's ``row_read`` into the row from
    column ``begin`` on."""

    def __init__(self, ports: list[RealPort | IntegerPort], begin: int):
        self.ports = ports
        self._table = (kernels.Port * len(ports))(*[p.port for p in ports])
        self._which = (ctypes.c_int * len(ports))(*range(len(ports)))
        self._offset = 8 * begin  # bytes into the row (float64)
        self._read = kernels.library().row_read
        self._arguments = (ctypes.addressof(self._table), ctypes.addressof(self._which),
                           len(ports))

    def __call__(self, row: np.ndarray, address: int, failure: kernels.Failure) -> None:
        table, which, count = self._arguments
        if self._read(table, which, count, address + self._offset, ctypes.addressof(failure)) < 0:
            port = self.ports[failure.index]
            raise port.instance.failure(port.call, failure.status)


class _Fmi3RealsRead:
    """An FMI 3.0 instance's recorded Real values, read by its port in Python (native.c's
    ``row_read`` makes FMI 2.0 calls only)."""

    def __init__(self, port, where: slice):
        self.port, self.where = port, where

    def __call__(self, row: np.ndarray, address: int, failure: kernels.Failure) -> None:
        self.port.get()
        row[self.where] = self.port.buffer


class _Fmi3ValuesRead:
    """One recorded Integer, Boolean or Enumeration variable of an FMI 3.0 instance, read in
    Python."""

    def __init__(self, instance: Instance, port: Port, where: slice):
        self.instance, self.variable, self.where = instance, port.variable, where

    def __call__(self, row: np.ndarray, address: int, failure: kernels.Failure) -> None:
        row[self.where] = self.instance.get_values(self.variable)
