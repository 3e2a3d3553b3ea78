"""The run loop's operations in C (``native.c``), for both executors and the FMU layer's ports:
the compiled library and its ctypes mirror (:mod:`master.kernels.compiled`) and the operations the
Python executor calls one at a time (:mod:`master.kernels.operations`)."""

from master.kernels.compiled import (GET, PORT_INTEGER, PORT_REAL, PORT_STRING, SET, Bond, Clock,
                                    Failure, Fmu, Grid, Joint, KernelsUnavailable, Loop, Operation,
                                    Port, Side, State, Stats, Strings, Table, library)
from master.kernels.operations import BondPower, JointKernel, TableKernel

__all__ = ["GET", "PORT_INTEGER", "PORT_REAL", "PORT_STRING", "SET", "Bond", "BondPower", "Clock",
           "Failure", "Fmu", "Grid", "Joint", "JointKernel", "KernelsUnavailable", "Loop",
           "Operation", "Port", "Side", "State", "Stats", "Strings", "Table", "TableKernel",
           "library"]
