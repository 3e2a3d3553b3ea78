"""The run loop's operations in C, for both executors: ``native.c`` compiled into one shared
library, and the ctypes mirror of the structures of ``native.h``.

The C executor (:mod:`master.cosim.native`) runs whole steps in it; the Python executor calls the
same operations one by one: a port's get and set (:mod:`master.fmu.instance`), a table input's
value, the joint step, the bonds' power (:mod:`master.kernels.operations`) and the functions of
:data:`_SIGNATURES` (the statistics, the time grid, a row's master columns), so that both compute
them with one piece of code. Since the FMU layer's ports are among them, this package sits below
both the engine and the FMU layer.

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

import master.locations as locations
from master.errors import RunFailure

SOURCE = Path(__file__).with_name("native.c")
HEADER = Path(__file__).with_name("native.h")
SHARED = locations.fmu_sources() / "shared"  # the FMUs' shared layer
JOINT_STEP = SHARED / "joint_step.h"  # the FMUs' joint-step ABI, which native.h includes
LINEAR = SHARED / "linear.c"  # the dense solver the FMUs use too
CFLAGS = ["-std=c11", "-O2", "-fPIC", "-shared", "-D_POSIX_C_SOURCE=199309L"]


# ---- the structures of native.h ---------------------------------------------------------------

PORT_REAL, PORT_INTEGER, PORT_STRING = range(3)  # what a Port's buffer holds (native.h)
GET, SET = 0, 1  # port_call's codes (native.h's OP_GET, OP_SET)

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
    "port_call": ([_P, _I], _I),  # by address, as clock_advance
    "row_read": ([_P, _P, _I, _P, _P], _L),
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
    raise KernelsUnavailable(f"the run loop's operations (master/kernels/native.c) could not be "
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
        raise RuntimeError("compiled.py's ctypes structures do not match native.h")


def _compile(path: Path) -> None:
    """Compile native.c into path (atomically: a concurrent run never loads half a file)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=path.parent) as scratch:
        made = Path(scratch) / path.name
        command = [os.environ.get("CC", "cc"), *CFLAGS, f"-I{locations.fmi_headers()}",
                   f"-I{SHARED}", f"-I{SOURCE.parent}", str(SOURCE), str(LINEAR),
                   "-o", str(made), "-lm"]
        subprocess.run(command, check=True, capture_output=True, text=True)
        os.replace(made, path)
