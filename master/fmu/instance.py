"""One FMU instance in a co-simulation: FMPy's FMU2Slave, and its raw FMI functions for the run loop.

FMPy's convenience methods build ctypes arrays on every call; in the run loop the master instead
calls the FMI functions with value-reference arrays and value buffers made once (:class:`RealPort`,
:class:`IntegerPort`), through its own handle of the FMU's shared library (:class:`_Library`): by
native.c's ``port_call`` (:mod:`master.kernels`), the same call the C executor makes.
Every call's status is checked; a failing call raises :class:`FmuError` with the FMU's last logged
error message, so the master can say which FMU failed, when and why.
"""

from __future__ import annotations

import ctypes
import enum
import logging
import os
import shutil
import tempfile
from ctypes import POINTER, addressof, byref, c_double, c_int, c_size_t, c_uint, c_void_p, cast
from pathlib import Path

import fmpy
import numpy as np
from fmpy import calloc, extract, free
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2False,
                       fmi2LastSuccessfulTime, fmi2Terminated, fmi2True)
from fmpy.logging import addLoggerProxy

import master.kernels as kernels
from master.fmu import binary
from master.fmu.interface import Interface, InterfaceError, Variable
from master.errors import RunFailure

log = logging.getLogger("exocosim.fmu")

class Status(enum.IntEnum):
    """The status an FMI call returns (fmi2Status; fmi3Status has the same values up to Fatal)."""

    OK = 0
    WARNING = 1
    DISCARD = 2
    ERROR = 3
    FATAL = 4
    PENDING = 5   # FMI 2.0 only: an asynchronous step still running

    @classmethod
    def name_of(cls, status: int) -> str:
        """The status's name as the standard writes it (``Discard``), or its number."""
        return cls(status).name.capitalize() if status in cls._value2member_map_ else str(status)


class FmuError(RunFailure):
    """An FMI call that returned Discard, Error or Fatal."""

    def __init__(self, fmu: str, call: str, status: int, message: str):
        name = Status.name_of(status)
        detail = f": {message}" if message else ""
        super().__init__(f"{fmu}: {call} returned {name}{detail}")
        self.fmu, self.call, self.status, self.message = fmu, call, status, message


class FmuTerminated(RunFailure):
    """An FMU that ended the simulation itself: fmi2DoStep returned Discard and
    fmi2GetBooleanStatus(fmi2Terminated) is true (FMI 3.0: fmi3DoStep set terminateSimulation);
    ``time`` is its last successful time.

    A fixed-step run ends there normally; an algorithm that cannot end early reports it as a
    failure (hence a RunFailure)."""

    def __init__(self, fmu: str, time: float):
        super().__init__(f"{fmu} ended the simulation at t = {time:.9g} s")
        self.fmu, self.time = fmu, time


class MessageLog:
    """The FMUs' logger callback: forwards to :mod:`logging` and keeps each FMU's last error."""

    def __init__(self) -> None:
        self.last_error: dict[str, str] = {}
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self.callbacks))  # formats the variadic message in C

    def _log(self, env, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        self.record(instance.decode(errors="replace") if instance else "?", status, message)

    def fmi3_logger(self, name: str):
        """The logger of one FMI 3.0 instance, whose messages name no instance (FMI 3.0's logger
        takes the instance environment, status, category and the formatted message)."""
        return lambda env, status, category, message: self.record(name, status, message)

    def record(self, name: str, status: int, message: bytes | None) -> None:
        """Forward one message of the instance ``name`` and keep it if it reports an error."""
        text = message.decode(errors="replace") if message else ""
        if status >= Status.DISCARD:
            self.last_error[name] = text
            log.error("%s: %s", name, text)
        elif status == Status.WARNING:
            log.warning("%s: %s", name, text)
        else:
            log.debug("%s: %s", name, text)


_OWNER = "exocosim.pid"  # in each extraction folder: the PID of the process using it


def extraction_folder(name: str) -> Path:
    """A new temporary folder for one FMU instance, marked with this process's PID. Folders left
    by processes that no longer run (killed before they could remove theirs) are removed first."""
    remove_stale_folders()
    # An instance of a nested SSP system is named by its path (sub/a): one folder all the same.
    folder = Path(tempfile.mkdtemp(prefix=f"exocosim-{name.replace('/', '-')}-"))
    (folder / _OWNER).write_text(f"{os.getpid()}\n")
    return folder


def remove_stale_folders() -> list[Path]:
    """Remove the extraction folders whose process is gone; returns them."""
    removed = []
    for folder in Path(tempfile.gettempdir()).glob("exocosim-*"):
        try:
            owner = int((folder / _OWNER).read_text())
        except (OSError, ValueError):
            continue  # not ours, or being created right now
        if not _running(owner):
            shutil.rmtree(folder, ignore_errors=True)
            removed.append(folder)
    return removed


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # another user's process
    return True


class _Library:
    """The FMU's shared library opened once more, for raw FMI calls with buffers made once.

    The operating system shares the loaded library with FMPy's handle; :meth:`close` releases this
    one after FMPy has released its own.
    """

    _VALUES = [c_void_p, POINTER(c_uint), c_size_t, c_void_p]  # component, vrs, count, values
    FMI2 = {
        "fmi2GetReal": _VALUES, "fmi2SetReal": _VALUES, "fmi2GetInteger": _VALUES,
        "fmi2GetBoolean": _VALUES, "fmi2SetInteger": _VALUES, "fmi2SetBoolean": _VALUES,
        "fmi2GetString": _VALUES, "fmi2SetString": _VALUES,
        "fmi2DoStep": [c_void_p, c_double, c_double, c_int],
        "fmi2GetFMUstate": [c_void_p, POINTER(c_void_p)], "fmi2SetFMUstate": [c_void_p, c_void_p],
        "fmi2FreeFMUstate": [c_void_p, POINTER(c_void_p)], "fmi2Terminate": [c_void_p],
    }

    def __init__(self, folder: Path, platform: str, model_identifier: str,
                 signatures: dict[str, list]):
        path = folder / "binaries" / platform / (model_identifier + fmpy.sharedLibraryExtension)
        self.dll = ctypes.CDLL(str(path))
        self.functions = {}
        for name, argtypes in signatures.items():
            function = getattr(self.dll, name)
            function.argtypes, function.restype = argtypes, c_int
            self.functions[name] = function

    def optional(self, name: str):
        """A function the FMU may not export (None if it does not)."""
        return getattr(self.dll, name, None)

    def close(self) -> None:
        fmpy.freeLibrary(self.dll._handle)


class Instance:
    """An instantiated FMI 2.0 FMU, extracted to its own folder (so two instances share no
    library)."""

    SLAVE = FMU2Slave
    PLATFORM = fmpy.platform
    SIGNATURES = _Library.FMI2
    # the FMI functions of the run loop and of the end, by what they do
    CALLS = {"get_real": "fmi2GetReal", "set_real": "fmi2SetReal", "step": "fmi2DoStep",
             "get_state": "fmi2GetFMUstate", "set_state": "fmi2SetFMUstate",
             "free_state": "fmi2FreeFMUstate", "terminate": "fmi2Terminate"}
    # FMPy's setter and getter of each type
    ACCESSORS = {"Real": ("setReal", "getReal"), "Integer": ("setInteger", "getInteger"),
                 "Enumeration": ("setInteger", "getInteger"),
                 "Boolean": ("setBoolean", "getBoolean"), "String": ("setString", "getString")}

    def __init__(self, name: str, iface: Interface, messages: MessageLog):
        self.name = name
        self.interface = iface
        self.messages = messages
        self._folder = extraction_folder(name)
        md = iface.model_description
        cwd = os.getcwd()
        try:
            extract(str(iface.path), str(self._folder))
            library = self._folder / "binaries" / self.PLATFORM / \
                (md.coSimulation.modelIdentifier + fmpy.sharedLibraryExtension)
            if library.is_file():
                binary.check(library)   # a truncated library would kill the process (SIGBUS)
            self.slave = self.SLAVE(guid=md.guid, unzipDirectory=str(self._folder),
                                    modelIdentifier=md.coSimulation.modelIdentifier,
                                    instanceName=name)
        except BaseException as error:  # FMPy raises plain exceptions for unloadable libraries
            os.chdir(cwd)  # FMPy leaves the library's folder as working directory when it fails
            shutil.rmtree(self._folder, ignore_errors=True)
            if not isinstance(error, Exception):
                raise
            reason = str(error).splitlines()[0] if str(error) else type(error).__name__
            raise InterfaceError(f"{iface.path}: the FMU's binary cannot be loaded "
                                 f"({reason})") from None
        self.library = _Library(self._folder, self.PLATFORM, md.coSimulation.modelIdentifier,
                                self.SIGNATURES)
        f = {what: self.library.functions[call] for what, call in self.CALLS.items()}
        self._get_real, self._set_real, self._do_step = f["get_real"], f["set_real"], f["step"]
        self._get_state, self._set_state = f["get_state"], f["set_state"]
        self._free_state, self._terminate = f["free_state"], f["terminate"]
        self._state = c_void_p()
        self.component = None
        self._stepping = False  # initialization done: Terminate is due before freeing
        # a call returned Error or Fatal: FMI then allows only freeing (or resetting) the instance
        self.broken = False

    def value_count(self, vrs: list[int]) -> int:
        """How many values the value references hold (FMI 2.0: one each)."""
        return len(vrs)

    # -- life cycle --

    def instantiate(self) -> None:
        try:
            self.slave.instantiate(callbacks=self.messages.callbacks, loggingOn=False)
        except Exception:
            raise self.failure("fmi2Instantiate", Status.ERROR) from None
        self.component = self.slave.component

    def setup(self, start: float, stop: float, tolerance: float | None = None) -> None:
        """The experiment: start and stop time and, if given, the relative tolerance."""
        self._call("fmi2SetupExperiment", self.slave.fmi2SetupExperiment, self.component,
                   fmi2False if tolerance is None else fmi2True, tolerance or 0.0, start, fmi2True,
                   stop)

    def enter_initialization(self) -> None:
        self._call("fmi2EnterInitializationMode", self.slave.fmi2EnterInitializationMode,
                   self.component)

    def exit_initialization(self) -> None:
        self._call("fmi2ExitInitializationMode", self.slave.fmi2ExitInitializationMode,
                   self.component)
        self._stepping = True

    def terminate(self) -> None:
        """End a run (fmi2Terminate where it initialized) and free its saved state, keeping the
        instance for :meth:`reset`."""
        if self.component is None:
            return
        if self.broken:  # FMI 2.0 and 3.0: after Error only free (or reset), no Terminate
            self._state, self._stepping = c_void_p(), False
            return
        if self._state:
            self._free_state(self.component, byref(self._state))
            self._state = c_void_p()
        if self._stepping:
            self._terminate(self.component)
            self._stepping = False

    def reset(self) -> None:
        """Back to the state right after fmi2Instantiate (fmi2Reset: every variable at its start
        value), for another run without unpacking and loading the FMU again."""
        self.terminate()
        self._call("fmi2Reset", self.slave.fmi2Reset, self.component)

    def close(self) -> None:
        """Terminate and free the instance and remove its folder; safe to call twice."""
        if self.component is not None:
            self.terminate()
            self.slave.freeInstance()  # also unloads FMPy's handle of the library
            self.component = None
        elif self.slave is not None:
            self.slave.freeLibrary()
        if self.slave is not None:
            self.library.close()
        self.slave = None
        shutil.rmtree(self._folder, ignore_errors=True)

    # -- values --

    def set_values(self, variable: Variable, values: list) -> None:
        """Set the elements of any variable (parameters before/in initialization)."""
        try:
            self.setter(variable)(variable.vrs, values)
        except Exception:
            raise self.failure(f"setting {variable.name}", Status.ERROR) from None

    def get_values(self, variable: Variable) -> list:
        """The elements of any variable (outside the run loop)."""
        try:
            values = self.getter(variable)(variable.vrs)
        except Exception:
            raise self.failure(f"getting {variable.name}", Status.ERROR) from None
        if variable.type == "String":  # FMPy returns FMI 2.0's C strings as bytes
            return [v.decode(errors="replace") if isinstance(v, bytes) else v or "" for v in values]
        return values

    def setter(self, variable: Variable):
        """FMPy's setter of the variable's type, called with its value references and values."""
        return getattr(self.slave, self.ACCESSORS[variable.type][0])

    def getter(self, variable: Variable):
        """FMPy's getter of the variable's type, called with its value references."""
        return getattr(self.slave, self.ACCESSORS[variable.type][1])

    def real_port(self, vrs: list[int], buffer: np.ndarray, factor: float = 1.0,
                  offset: float = 0.0) -> "RealPort":
        """Fast get/set of Real value references into/from ``buffer`` (float64, len(vrs)); a get
        leaves ``factor * value + offset`` in the buffer."""
        return RealPort(self, vrs, buffer, factor, offset)

    # -- stepping and state --

    def do_step(self, t: float, h: float, final: bool) -> None:
        """One communication step; ``final`` promises no rollback before ``t`` (FMI's noSet...)."""
        status = self._do_step(self.component, t, h, fmi2True if final else fmi2False)
        if status > Status.WARNING:
            self.raise_step_failure(t, h, status)

    def raise_step_failure(self, t: float, h: float, status: int):
        """Raise what a failed fmi2DoStep from t over h means: FmuTerminated where the FMU ended the
        simulation (Discard with fmi2Terminated), else FmuError."""
        if status == Status.DISCARD and self._status(self.slave.getBooleanStatus, fmi2Terminated, False):
            raise FmuTerminated(self.name, self._status(self.slave.getRealStatus,
                                                        fmi2LastSuccessfulTime, t))
        raise self.failure(f"fmi2DoStep(t={t:.9g}, h={h:.3g})", status)

    @staticmethod
    def _status(inquire, kind: int, default):
        """A status the FMU may not provide (FMPy raises where the call does not return OK)."""
        try:
            return inquire(kind)
        except Exception:  # noqa: BLE001 - an FMU without the status inquiry
            return default

    def step_addresses(self) -> tuple[int, int]:
        """Component and fmi2DoStep as C addresses (for a loop outside Python)."""
        return self.component, cast(self._do_step, c_void_p).value

    def joint_addresses(self) -> tuple[int, int, int, int]:
        """Component, exocosimJointSystem, exocosimJointFinish as C addresses and the number of
        coordinates, for the monolithic algorithm (fmu_sources/shared/fmu.h, "Joint steps").
        Raises FmuError if the FMU offers no joint step."""
        system, finish = (self.library.optional(f"exocosimJoint{n}") for n in ("System", "Finish"))
        size = self.library.optional("exocosimJointSize")
        if system is None or finish is None or size is None:
            raise FmuError(self.name, "exocosimJointSystem", 3,
                           "the FMU offers no joint step (it is not built with joint_step: "
                           "true), so the monolithic algorithm cannot integrate it")
        size.argtypes, size.restype = [c_void_p], c_int
        return (self.component, cast(system, c_void_p).value, cast(finish, c_void_p).value,
                size(self.component))

    def save_state(self) -> None:
        """Keep the FMU's state (one slot, reused) for :meth:`restore_state`."""
        status = self._get_state(self.component, byref(self._state))
        if status > Status.WARNING:
            raise self.failure(self.CALLS["get_state"], status)

    def restore_state(self) -> None:
        status = self._set_state(self.component, self._state)
        if status > Status.WARNING:
            raise self.failure(self.CALLS["set_state"], status)

    # -- helpers --

    def _call(self, label: str, function, *args) -> None:
        try:
            function(*args)
        except Exception:
            raise self.failure(label, Status.ERROR) from None

    def last_error(self) -> str:
        return self.messages.last_error.pop(self.name, "")

    def failure(self, call: str, status: int) -> FmuError:
        """The error of ``call``, which returned ``status``, with the FMU's last logged error. From
        Error on the instance is marked broken: FMI then allows only freeing it."""
        if status >= Status.ERROR:
            self.broken = True
        return FmuError(self.name, call, status, self.last_error())


class _KernelPort:
    """Value references of one instance bound to a buffer, read and set by native.c's
    ``port_call`` (:mod:`master.kernels`), the call the C executor makes for the same port: a
    :attr:`port` structure it copies into its own table of ports."""

    __slots__ = ("instance", "call", "set_call", "port", "_vrs", "_call", "_address")

    def _bind(self, instance: Instance, get, set_, vrs: list[int], buffer: int, kind: int,
              factor: float = 1.0, offset: float = 0.0) -> None:
        self.instance = instance
        self._vrs = (c_uint * len(vrs))(*vrs)
        self.port = kernels.Port(instance.component, cast(get, c_void_p).value,
                                 cast(set_, c_void_p).value, addressof(self._vrs), len(vrs),
                                 buffer, kind, factor, offset)
        self._call = kernels.library().port_call
        self._address = addressof(self.port)

    def get(self) -> None:
        """Read the FMU's values into the buffer."""
        status = self._call(self._address, kernels.GET)
        if status > Status.WARNING:
            raise self.instance.failure(self.call, status)

    def set(self) -> None:
        """Send the buffer's values to the FMU."""
        status = self._call(self._address, kernels.SET)
        if status > Status.WARNING:
            raise self.instance.failure(self.set_call, status)


class IntegerPort(_KernelPort):
    """An Integer, Enumeration or Boolean variable of one FMI 2.0 instance bound to a C int buffer
    (FMI 2.0 passes both fmi2Integer and fmi2Boolean as int): a connection's read or write, or a
    recorded variable read by a loop outside Python. Two ports may share one buffer (``values``):
    the source and the target of a connection."""

    __slots__ = ("values",)

    def __init__(self, instance: Instance, variable: Variable, values=None):
        boolean = variable.type == "Boolean"
        self.call = "fmi2GetBoolean" if boolean else "fmi2GetInteger"
        self.set_call = "fmi2SetBoolean" if boolean else "fmi2SetInteger"
        self.values = values if values is not None else (c_int * variable.size)()
        functions = instance.library.functions
        self._bind(instance, functions[self.call], functions[self.set_call], variable.vrs,
                   addressof(self.values), kernels.PORT_INTEGER)


class RealPort(_KernelPort):
    """A set of Real value references of one FMI 2.0 instance bound to a float64 buffer. What a get
    reads is mapped to ``factor * value + offset`` (a connection's linear transformation; 1 and 0
    leave it as read) by native.c, as in the C executor. (An FMI 3.0 instance's ports are
    :mod:`master.fmu.fmi3_instance`'s, in Python: native.c makes FMI 2.0 calls.)"""

    __slots__ = ("buffer", "factor", "offset")

    def __init__(self, instance: Instance, vrs: list[int], buffer: np.ndarray, factor: float = 1.0,
                 offset: float = 0.0):
        check_buffer(instance, vrs, buffer)
        self.buffer = buffer
        self.factor, self.offset = float(factor), float(offset)
        self.call, self.set_call = instance.CALLS["get_real"], instance.CALLS["set_real"]
        self._bind(instance, instance._get_real, instance._set_real, vrs, buffer.ctypes.data,
                   kernels.PORT_REAL, self.factor, self.offset)


def check_buffer(instance: Instance, vrs: list[int], buffer: np.ndarray) -> None:
    """Raise ValueError unless ``buffer`` is a contiguous float64 array of the references' values."""
    if buffer.dtype != np.float64 or not buffer.flags.c_contiguous or \
            len(buffer) != instance.value_count(vrs):
        raise ValueError("a port needs a contiguous float64 buffer of the references' values")
