"""The operations of native.c that the Python executor calls one at a time, bound to the buffers
they read and write: a table input's value (:class:`TableKernel`), the bonds' power
(:class:`BondPower`) and the joint step (:class:`JointKernel`). A port's get and set are
:class:`master.fmu.instance.RealPort`'s and ``IntegerPort``'s, on native.c's ``port_call``."""

from __future__ import annotations

import ctypes

import numpy as np

from master.kernels.compiled import Bond, Failure, Joint, Side, Table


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
