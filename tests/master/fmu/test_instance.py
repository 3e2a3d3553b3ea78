"""master.fmu.instance: an FMI 2.0 instance's ports, read and set by native.c's port_call (the call
the C executor makes for the same port)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from master.fmu import interface
from master.fmu.instance import FmuError, Instance, IntegerPort, MessageLog

X0 = [0.1, -0.3, 1e-7]


@pytest.fixture
def mass(test_fmus) -> Iterator[Instance]:
    """The test mass, initialized at x0 = X0."""
    instance = Instance("mass", interface.read(test_fmus["mass"]), MessageLog())
    try:
        instance.instantiate()
        instance.setup(0.0, 1.0)
        instance.set_values(instance.interface.variables["x0"], X0)
        instance.enter_initialization()
        instance.exit_initialization()
        yield instance
    finally:
        instance.close()


def test_a_real_port_reads_factor_times_value_plus_offset_in_two_roundings(mass):
    x = mass.interface.variables["x"]
    raw, scaled = np.zeros(3), np.zeros(3)
    mass.real_port(x.vrs, raw).get()
    mass.real_port(x.vrs, scaled, 1 / 3, 273.15).get()
    assert raw.tolist() == X0
    # the product rounded, then the sum (as an FMI 3.0 port computes it in numpy)
    np.testing.assert_array_equal(scaled, np.add(np.multiply(raw, 1 / 3), 273.15))


def test_a_real_port_sets_what_its_buffer_holds(mass):
    force = mass.interface.variables["F"]
    mass.real_port(force.vrs, np.array([1.5, -2.0, 1e300]), 2.0, 1.0).set()  # set: no transformation
    assert mass.get_values(force) == [1.5, -2.0, 1e300]


def test_an_integer_port_reads_an_enumeration_and_an_integer_through_its_int_buffer(mass):
    ports = [IntegerPort(mass, mass.interface.variables[name]) for name in ("mode", "mode_index")]
    for port in ports:
        port.get()
    assert [list(port.values) for port in ports] == [[1], [1]]  # free, its item's value


def test_a_failed_get_names_the_fmu_and_the_call(mass):
    with pytest.raises(FmuError, match=r"^mass: fmi2GetReal returned Error: .*9999"):
        mass.real_port([9999], np.zeros(1)).get()
    assert mass.broken
