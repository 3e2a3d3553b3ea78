"""The run loop's operations in C, for both executors: ``native.c`` compiled into one shared library.

The C executor (:mod:`master.cosim.native`) runs whole steps in it; the Python executor calls the same
operations one by one (a table input's value at a time, :class:`TableKernel`; the joint step,
:class:`JointKernel`; the bonds' power, :class:`BondPower`; the statistics, the time grid and a
row's master columns through the functions of :data:`_SIGNATURES`), so that both compute them with
one piece of code.

``native.c`` is compiled on first use with the system's C compiler (``$CC``, default ``cc``) into
``build/`` (an installed package: the user cache, :mod:`master.locations`); without a compiler
:func:`library` raises :class:`KernelsUnavailable`: no run goes on without these operations. The
ctypes structures below mirror ``native.h``; their layout is checked against the compiled
library's when it loads.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np

import master.locations as locations
from master.errors import RunFailure
from master.fmu import build

SOURCE = Path(__file__).with_name("native.c")
HEADER = Path(__file__).with_name("native.h")
JOINT_STEP = build.SHARED / "joint_step.h"  # the FMUs' joint-step ABI, which native.h includes
LINEAR = build.SHARED / "linear.c"  # the dense solver the FMUs use too
CFLAGS = ["-std=c11", "-O2", "-fPIC", "-shared", "-D_POSIX_C_SOURCE=199309L"]


# ---- the structures of native.h ---------------------------------------------------------------

class Port(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("get", ctypes.c_void_p), ("set", ctypes.c_void_p),
                ("vrs", ctypes.c_void_p), ("n", ctypes.c_size_t), ("buffer", ctypes.c_void_p),
                ("kind", ctypes.c_int), ("factor", ctypes.c_double),
                ("offset", ctypes.c_double)]


class Strings(ctypes.Structure):
    _fields_ = [("copies", ctypes.c_void_p), ("capacity", ctypes.c_void_p),
                ("fetched", ctypes.c_void_p)]


class Fmu(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("do_step", ctypes.c_void_p)]


class Side(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("system", ctypes.c_void_p),
                ("finish", ctypes.c_void_p), ("n", ctypes.c_int), ("fmu", ctypes.c_int)]


class Joint(ctypes.Structure):
    _fields_ = [("side", Side * 2), ("K", ctypes.c_void_p), ("D", ctypes.c_void_p),
                ("work", ctypes.c_void_p)]


class Operation(ctypes.Structure):
    _fields_ = [("code", ctypes.c_int), ("index", ctypes.c_int)]


class Table(ctypes.Structure):
    _fields_ = [("times", ctypes.c_void_p), ("values", ctypes.c_void_p), ("rows", ctypes.c_int),
                ("width", ctypes.c_int), ("hold", ctypes.c_int), ("target", ctypes.c_void_p)]


class Bond(ctypes.Structure):
    _fields_ = [("force_out", ctypes.c_void_p), ("velocity_out", ctypes.c_void_p),
                ("force_held", ctypes.c_void_p), ("velocity_held", ctypes.c_void_p),
                ("n", ctypes.c_int)]


class Grid(ctypes.Structure):
    _fields_ = [("start", ctypes.c_double), ("stop", ctypes.c_double), ("step", ctypes.c_double),
                ("interval", ctypes.c_double), ("steps", ctypes.c_long)]


class Stats(ctypes.Structure):
    _fields_ = [("steps", ctypes.c_long), ("iterations_total", ctypes.c_long),
                ("iterations_max", ctypes.c_long), ("rollbacks", ctypes.c_long),
                ("simulated_time", ctypes.c_double), ("step_min", ctypes.c_double),
                ("step_max", ctypes.c_double), ("energy_residual", ctypes.c_double),
                ("energy_residual_abs", ctypes.c_double), ("power_residual_max", ctypes.c_double)]


class Failure(ctypes.Structure):
    _fields_ = [("code", ctypes.c_int), ("index", ctypes.c_int), ("status", ctypes.c_int)]


class Loop(ctypes.Structure):
    _fields_ = [("fmus", ctypes.c_void_p), ("ports", ctypes.c_void_p),
                ("schedule", ctypes.c_void_p), ("schedule_length", ctypes.c_int),
                ("joints", ctypes.c_void_p),
                ("tables", ctypes.c_void_p), ("table_count", ctypes.c_int),
                ("bonds", ctypes.c_void_p), ("bond_count", ctypes.c_int),
                ("bond_reads", ctypes.c_void_p), ("bond_read_count", ctypes.c_int),
                ("bond_residual", ctypes.c_void_p), ("bond_exchanged", ctypes.c_void_p),
                ("inputs", ctypes.c_void_p), ("input_count", ctypes.c_int),
                ("record_ports", ctypes.c_void_p), ("record_count", ctypes.c_int),
                ("rows", ctypes.c_void_p), ("row_width", ctypes.c_int),
                ("row_capacity", ctypes.c_long), ("fmu_seconds", ctypes.c_void_p),
                ("stats", ctypes.c_void_p), ("grid", Grid)]


class Clock(ctypes.Structure):
    _fields_ = [("k", ctypes.c_long), ("t", ctypes.c_double), ("next_record", ctypes.c_double)]


class State(ctypes.Structure):
    _fields_ = [("clock", Clock), ("rows", ctypes.c_long), ("failure", Failure)]


_STRUCTURES = (Port, Strings, Fmu, Side, Joint, Operation, Table, Bond, Grid, Stats, Failure, Loop,
               Clock, State)


def layout() -> list[int]:
    """The mirror's layout in native_layout()'s order: each structure's size, then its offsets."""
    values = []
    for structure in _STRUCTURES:
        values.append(ctypes.sizeof(structure))
        values += [getattr(structure, name).offset for name, _ in structure._fields_]
    return values


# ---- the compiled library ---------------------------------------------------------------------

_library: ctypes.CDLL | None = None
_compile_failed: str | None = None
_P, _D, _I, _L = ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_long
_SIGNATURES = {  # name: (argument types, return type)
    "native_run": ([ctypes.POINTER(Loop), ctypes.POINTER(State), _L], _I),
    "joint_work_size": ([_I, _I], _L),
    "native_layout": ([ctypes.POINTER(ctypes.c_size_t), ctypes.c_size_t], ctypes.c_size_t),
    "strings_store": ([ctypes.POINTER(Strings), ctypes.c_size_t, ctypes.c_char_p], _I),
    "strings_release": ([ctypes.POINTER(Strings), ctypes.c_size_t], None),
    "native_apply_table": ([ctypes.POINTER(Table), _D], None),
    "joint_step": ([ctypes.POINTER(Joint), _D, _D, _P, ctypes.POINTER(Failure)], _I),
    "bonds_power": ([_P, _I, _P, _P], None),
    "stats_account": ([ctypes.POINTER(Stats), _D, _L, _P, _I, _I], None),
    "grid_make": ([_D, _D, _D, _D], Grid),
    "grid_step": ([ctypes.POINTER(Grid), _L], _D),
    # by address: the Python executor calls it every step, and converts plain addresses fastest
    "clock_advance": ([_P, _P, _D, _I, _P, _L, _P, _I, _I], _I),
    "row_write": ([_P, _D, _D, _L, _D, _P, _I], _P),
}


class KernelsUnavailable(RunFailure):
    """native.c could not be compiled: no run can go on without its operations."""


def library() -> ctypes.CDLL:
    """native.c compiled (once per version of the sources); :class:`KernelsUnavailable` if it
    cannot be (no C compiler, no writable build folder)."""
    global _library, _compile_failed
    if _library is not None:
        return _library
    if _compile_failed is None:
        try:
            sources = b"".join(p.read_bytes() for p in (SOURCE, HEADER, JOINT_STEP, LINEAR))
            digest = hashlib.sha256(sources + " ".join(CFLAGS).encode()).hexdigest()[:16]
            path = locations.build() / f"native-{digest}.so"
            if not path.exists():
                _compile(path)
        except (OSError, subprocess.CalledProcessError) as error:
            detail = (getattr(error, "stderr", "") or str(error)).strip()
            _compile_failed = detail.splitlines()[-1] if detail else type(error).__name__
        else:
            _library = _load(path)
            return _library
    raise KernelsUnavailable(f"the run loop's operations (master/cosim/native.c) could not be "
                             f"compiled, a C compiler is needed ($CC, default cc): "
                             f"{_compile_failed}")


def _load(path: Path) -> ctypes.CDLL:
    lib = ctypes.CDLL(str(path))
    for name, (arguments, result) in _SIGNATURES.items():
        function = getattr(lib, name)
        function.argtypes, function.restype = arguments, result
    _check_layout(lib)
    return lib


def _check_layout(lib: ctypes.CDLL) -> None:
    expected = layout()
    out = (ctypes.c_size_t * (len(expected) + 1))()
    count = lib.native_layout(out, len(out))
    if list(out[:count]) != expected:
        raise RuntimeError("kernels.py's ctypes structures do not match native.h")


def _compile(path: Path) -> None:
    """Compile native.c into path (atomically: a concurrent run never loads half a file)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=path.parent) as scratch:
        made = Path(scratch) / path.name
        command = [os.environ.get("CC", "cc"), *CFLAGS, f"-I{build.fmi_headers()}",
                   f"-I{build.SHARED}", f"-I{SOURCE.parent}", str(SOURCE), str(LINEAR),
                   "-o", str(made), "-lm"]
        subprocess.run(command, check=True, capture_output=True, text=True)
        os.replace(made, path)


# ---- the operations the Python executor calls ---------------------------------------------------

class TableKernel:
    """One table input as native.c applies it (``native_apply_table``): its value at a time
    written into ``target``.

    ======  ======================================================================================
    times   the table's times, strictly increasing (n)
    values  its values, one row per time (n x width)
    hold    hold the earlier row between rows instead of interpolating linearly
    target  the slice of the network's inputs the values go to (width)
    ======  ======================================================================================
    """

    def __init__(self, lib: ctypes.CDLL, times: np.ndarray, values: np.ndarray, hold: bool,
                 target: np.ndarray):
        self.times = np.ascontiguousarray(times, dtype=float)
        self.values = np.ascontiguousarray(values, dtype=float).reshape(len(self.times), -1)
        self.target = target
        self.table = Table(self.times.ctypes.data, self.values.ctypes.data, len(self.times),
                           self.values.shape[1], int(hold), target.ctypes.data)
        self._apply = lib.native_apply_table
        self._pointer = ctypes.byref(self.table)

    def apply(self, t: float) -> None:
        """Write the table's value at ``t`` into the target."""
        self._apply(self._pointer, t)


class BondPower:
    """The power of a network's bonds as native.c measures it (``bonds_power``), from the
    buffers each bond's reads fill: :attr:`residual` (P_coupling - P_side) and :attr:`exchanged`
    (P_coupling) [W], one per bond.

    ======  ======================================================================================
    bonds   per bond its (force_out, velocity_out, force_held, velocity_held) float64 buffers
    ======  ======================================================================================
    """

    def __init__(self, lib: ctypes.CDLL, bonds: list[tuple[np.ndarray, ...]]):
        self.count = len(bonds)
        self.residual = np.zeros(self.count)
        self.exchanged = np.zeros(self.count)
        self.bonds = (Bond * max(1, self.count))(
            *[Bond(*(buffer.ctypes.data for buffer in buffers), len(buffers[0]))
              for buffers in bonds])
        self.residual_address = self.residual.ctypes.data
        self._arguments = (ctypes.addressof(self.bonds), self.count, self.residual_address,
                           self.exchanged.ctypes.data)
        self._power = lib.bonds_power

    def measure(self) -> None:
        """Each bond's power, from what its buffers hold now."""
        self._power(*self._arguments)


class JointKernel:
    """The joint step of two FMUs as native.c takes it (``joint_step``).

    ========  ====================================================================================
    sides     per side its joint-step addresses (component, system, finish, n) and its FMU's index
    K, D      the coupling's stiffness and damping per world axis (6 each), read before each step
    fmus      the number of FMUs (the length of :attr:`seconds`)
    ========  ====================================================================================
    """

    def __init__(self, lib: ctypes.CDLL, sides: list[tuple[int, int, int, int, int]],
                 K: np.ndarray, D: np.ndarray, fmus: int):
        self.work = np.zeros(lib.joint_work_size(sides[0][3], sides[1][3]))
        self.joint = Joint((Side * 2)(*[Side(*side) for side in sides]), K.ctypes.data,
                           D.ctypes.data, self.work.ctypes.data)
        self.failure = Failure()
        self.seconds = np.zeros(fmus)  # wall seconds of each side's calls, by FMU (added to)
        self._arguments = (ctypes.byref(self.joint), self.seconds.ctypes.data,
                           ctypes.byref(self.failure))
        self._step = lib.joint_step

    def step(self, t: float, h: float) -> int:
        """The step from t over h: 1, 0 (a side failed: :attr:`failure`) or -1 (singular)."""
        joint, seconds, failure = self._arguments
        return self._step(joint, t, h, seconds, failure)
