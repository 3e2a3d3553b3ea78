"""One FMI 3.0 Co-Simulation FMU instance: FMPy's FMU3Slave behind the calls of
:class:`master.fmu.instance.Instance`, so the Python executor runs it beside FMI 2.0 FMUs.

What differs from FMI 2.0: the binary's platform folder (x86_64-linux); FMI 3.0's logger names no
instance, so each instance gets its own; start and stop time go to fmi3EnterInitializationMode
(there is no fmi2SetupExperiment); every variable is read and set by the call of its own type
(fmi3GetFloat32, fmi3SetUInt8, ...; an Enumeration by Int64), with the number of values after the
value references, since an array variable's one value reference holds all its elements; and
fmi3DoStep says itself that the FMU ends the simulation (terminateSimulation, lastSuccessfulTime)
where FMI 2.0 returns Discard and answers fmi2GetBooleanStatus(fmi2Terminated)."""

from __future__ import annotations

from ctypes import POINTER, byref, c_bool, c_double, c_size_t, c_uint, c_void_p

import fmpy
import numpy as np
from fmpy.fmi3 import FMU3Slave

from master.fmu.instance import FmuError, FmuTerminated, Instance, Status, check_buffer
from master.fmu.interface import Variable

_VALUES = [c_void_p, POINTER(c_uint), c_size_t, c_void_p, c_size_t]  # ..., values, their count
_FLAG = POINTER(c_bool)


class Fmi3Instance(Instance):
    """An instantiated FMI 3.0 Co-Simulation FMU (no event mode, no early return)."""

    SLAVE = FMU3Slave
    PLATFORM = fmpy.platform_tuple
    SIGNATURES = {
        "fmi3GetFloat64": _VALUES, "fmi3SetFloat64": _VALUES,
        "fmi3DoStep": [c_void_p, c_double, c_double, c_bool, _FLAG, _FLAG, _FLAG,
                       POINTER(c_double)],
        "fmi3GetFMUState": [c_void_p, POINTER(c_void_p)], "fmi3SetFMUState": [c_void_p, c_void_p],
        "fmi3FreeFMUState": [c_void_p, POINTER(c_void_p)], "fmi3Terminate": [c_void_p],
    }
    CALLS = {"get_real": "fmi3GetFloat64", "set_real": "fmi3SetFloat64", "step": "fmi3DoStep",
             "get_state": "fmi3GetFMUState", "set_state": "fmi3SetFMUState",
             "free_state": "fmi3FreeFMUState", "terminate": "fmi3Terminate"}

    def instantiate(self) -> None:
        # the variable and the number of values of each value reference
        self._variables = {vr: v for v in self.interface.variables.values() for vr in v.vrs}
        self._sizes = {vr: v.size // len(v.vrs) for vr, v in self._variables.items()}
        # what fmi3DoStep reports besides its status, made once
        self._event, self._ended, self._early = c_bool(), c_bool(), c_bool()
        self._reached = c_double()
        self._flags = (byref(self._event), byref(self._ended), byref(self._early),
                       byref(self._reached))
        try:
            self.slave.instantiate(loggingOn=False,
                                   logMessage=self.messages.fmi3_logger(self.name))
        except Exception:
            raise self.failure("fmi3InstantiateCoSimulation", Status.ERROR) from None
        self.component = self.slave.component

    def setup(self, start: float, stop: float, tolerance: float | None = None) -> None:
        self._experiment = (start, stop, tolerance)  # given on entering initialization

    def enter_initialization(self) -> None:
        start, stop, tolerance = self._experiment
        self._call("fmi3EnterInitializationMode", self.slave.enterInitializationMode, tolerance,
                   start, stop)

    def exit_initialization(self) -> None:
        self._call("fmi3ExitInitializationMode", self.slave.exitInitializationMode)
        self._stepping = True

    def reset(self) -> None:
        """As :meth:`Instance.reset`, by fmi3Reset."""
        self.terminate()
        self._call("fmi3Reset", self.slave.reset)

    def value_count(self, vrs: list[int]) -> int:
        return sum(self._sizes[vr] for vr in vrs)

    def setter(self, variable: Variable):
        return getattr(self.slave, "set" + _call_type(variable))

    def getter(self, variable: Variable):
        get = getattr(self.slave, "get" + _call_type(variable))
        return lambda vrs: get(vrs, nValues=variable.size)

    def real_port(self, vrs: list[int], buffer: np.ndarray, factor: float = 1.0,
                  offset: float = 0.0) -> "Float64Port | TypedRealPort":
        """As :meth:`Instance.real_port`; where a value reference is a Float32 one, a port that
        reads and sets each by the call of its own type."""
        if all(self._variables[vr].float64 for vr in vrs):
            return Float64Port(self, vrs, buffer, factor, offset)
        return TypedRealPort(self, vrs, buffer, factor, offset)

    def do_step(self, t: float, h: float, final: bool) -> None:
        """One communication step; FmuTerminated where the FMU asks to end the simulation (at its
        lastSuccessfulTime), FmuError where the step fails."""
        status = self._do_step(self.component, t, h, final, *self._flags)
        if self._ended.value and status <= Status.DISCARD:
            raise FmuTerminated(self.name, self._reached.value)
        if status > Status.WARNING:
            raise self.failure(f"fmi3DoStep(t={t:.9g}, h={h:.3g})", status)

    def step_addresses(self) -> tuple[int, int]:
        raise FmuError(self.name, "fmi3DoStep", 3, "the C executor runs FMI 2.0 FMUs only")


def _call_type(variable: Variable) -> str:
    """The type in the names of FMI 3.0's get and set calls for a variable (an Enumeration is an
    Int64)."""
    return "Int64" if variable.type == "Enumeration" else variable.fmi_type


def _transform(buffer: np.ndarray, factor: float, offset: float) -> None:
    """A connection's linear transformation of the values read, in place: factor * value + offset
    in two roundings, as native.c's ``port_call`` makes it for an FMI 2.0 port."""
    if factor != 1.0 or offset != 0.0:
        np.multiply(buffer, factor, out=buffer)
        np.add(buffer, offset, out=buffer)


class Float64Port:
    """Float64 value references of an FMI 3.0 instance bound to a float64 buffer: the interface of
    :class:`~master.fmu.instance.RealPort`, by fmi3GetFloat64 and fmi3SetFloat64 with the value
    references and the buffer made once. Its get and its transformation are made here, in Python:
    native.c's ``port_call``, which an FMI 2.0 port calls, makes FMI 2.0 calls only (so does the C
    executor, which runs no FMI 3.0 FMU)."""

    __slots__ = ("instance", "buffer", "factor", "offset", "_vrs", "_get", "_set", "_arguments")

    def __init__(self, instance: Fmi3Instance, vrs: list[int], buffer: np.ndarray,
                 factor: float = 1.0, offset: float = 0.0):
        check_buffer(instance, vrs, buffer)
        self.instance, self.buffer = instance, buffer
        self.factor, self.offset = float(factor), float(offset)
        self._vrs = (c_uint * len(vrs))(*vrs)
        self._get, self._set = instance._get_real, instance._set_real
        # the value references, their count, the values and their count (an array's value
        # reference holds all its elements)
        self._arguments = (instance.component, self._vrs, len(vrs),
                           buffer.ctypes.data_as(POINTER(c_double)), len(buffer))

    def get(self) -> None:
        status = self._get(*self._arguments)
        if status > Status.WARNING:
            raise self.instance.failure(self.instance.CALLS["get_real"], status)
        _transform(self.buffer, self.factor, self.offset)

    def set(self) -> None:
        status = self._set(*self._arguments)
        if status > Status.WARNING:
            raise self.instance.failure(self.instance.CALLS["set_real"], status)


class TypedRealPort:
    """Real value references of an FMI 3.0 instance, some of them Float32, bound to one float64
    buffer in order: each read and set by the call of its own type (a Float32 value is widened to
    a double when read and rounded to the nearest float when set). The same interface as
    :class:`~master.fmu.instance.RealPort`, factor and offset included, for the Python executor
    (in Python, as :class:`Float64Port`)."""

    def __init__(self, instance: Fmi3Instance, vrs: list[int], buffer: np.ndarray,
                 factor: float = 1.0, offset: float = 0.0):
        if len(buffer) != instance.value_count(vrs):
            raise ValueError("a port needs a buffer of the references' values")
        self.instance, self.buffer = instance, buffer
        self.factor, self.offset = float(factor), float(offset)
        self._parts = []  # (type in the call's name, [value reference], its values in the buffer)
        begin = 0
        for vr in vrs:
            where = slice(begin, begin + instance._sizes[vr])
            self._parts.append((_call_type(instance._variables[vr]), [vr], where))
            begin = where.stop

    def get(self) -> None:
        slave = self.instance.slave
        for kind, vr, where in self._parts:
            try:
                self.buffer[where] = getattr(slave, "get" + kind)(vr, where.stop - where.start)
            except Exception:
                raise self.instance.failure(f"fmi3Get{kind}", 3) from None
        _transform(self.buffer, self.factor, self.offset)

    def set(self) -> None:
        slave = self.instance.slave
        for kind, vr, where in self._parts:
            try:
                getattr(slave, "set" + kind)(vr, self.buffer[where].tolist())
            except Exception:
                raise self.instance.failure(f"fmi3Set{kind}", 3) from None
