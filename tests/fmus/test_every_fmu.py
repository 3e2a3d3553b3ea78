"""What every FMU of the project must do: validate, simulate alone (and reproduce its golden output),
roll back, serialize, reject bad calls, and free its memory."""

import ctypes

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from master.fmu import build
from tests.conftest import Fmu
from tests.fmus import golden

NAMES = list(build.source_dirs())


def real_outputs(fmu: Fmu) -> list[int]:
    return [v.valueReference for v in fmu.description.modelVariables
            if v.causality == "output" and v.type == "Real"]


def trajectory(fmu: Fmu, refs: list[int], steps: int, h: float) -> np.ndarray:
    rows = []
    for _ in range(steps):
        fmu.step(h)
        rows.append(fmu.slave.getReal(refs))
    return np.array(rows)


@pytest.mark.parametrize("name", NAMES)
def test_validates_without_problems(fmus, name):
    assert validate_fmu(str(fmus[name])) == []


@pytest.mark.parametrize("name", NAMES)
def test_simulates_alone_with_its_defaults(fmus, name):
    fmu = Fmu(fmus[name])
    stop = min(float(fmu.description.defaultExperiment.stopTime), 0.5)
    fmu.close()
    result = simulate_fmu(str(fmus[name]), stop_time=stop)
    assert result["time"][-1] == pytest.approx(stop)
    for column in result.dtype.names:
        assert np.all(np.isfinite(result[column].astype(float))), column


@pytest.mark.parametrize("name", NAMES)
def test_a_short_run_reproduces_its_golden_output(fmus, name):
    """The standalone run of tests/fmus/golden.py gives the numbers stored in golden.csv (after a
    change meant to change them: python -m tests.fmus.golden NAME)."""
    columns, rows = golden.simulate(fmus[name])
    expected_columns, expected = golden.stored(name)
    assert columns == expected_columns
    assert rows.shape == expected.shape
    np.testing.assert_allclose(rows, expected, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_rollback_and_serialization_reproduce_the_trajectory_bit_identically(open_fmu, name):
    fmu = open_fmu(name).initialize()
    refs, h = real_outputs(fmu), float(fmu.description.defaultExperiment.stepSize)
    trajectory(fmu, refs, 5, h)
    state = fmu.slave.getFMUstate()
    serialized = fmu.slave.serializeFMUstate(state)
    t_saved = fmu.time
    first = trajectory(fmu, refs, 20, h)

    fmu.slave.setFMUstate(state)
    fmu.time = t_saved
    np.testing.assert_array_equal(trajectory(fmu, refs, 20, h), first)

    restored = fmu.slave.deSerializeFMUstate(serialized)
    fmu.slave.setFMUstate(restored)
    fmu.time = t_saved
    np.testing.assert_array_equal(trajectory(fmu, refs, 20, h), first)
    fmu.slave.freeFMUstate(restored)
    fmu.slave.freeFMUstate(state)


@pytest.mark.parametrize("name", NAMES)
def test_unknown_value_reference_is_an_error_with_a_message(open_fmu, name):
    fmu = open_fmu(name)
    with pytest.raises(Exception):
        fmu.slave.getReal([10**6])
    assert any("unknown value reference" in m for m in fmu.messages)


@pytest.mark.parametrize("name", NAMES)
def test_calls_in_the_wrong_state_are_errors(open_fmu, name):
    fmu = open_fmu(name)
    with pytest.raises(Exception):
        fmu.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.001)
    assert any("not allowed" in m for m in fmu.messages)


class MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in
                ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks",
                 "fordblks", "keepcost")]


def heap_in_use() -> int:
    """Bytes the C heap has handed out and not yet been given back (glibc's mallinfo2)."""
    libc = ctypes.CDLL(None)
    libc.mallinfo2.restype = MallInfo2
    info = libc.mallinfo2()
    return info.uordblks + info.hblkhd


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_instantiating_and_freeing_1000_times_leaks_no_memory(fmus, name):
    fmu = Fmu(fmus[name])

    def cycle(n):
        for _ in range(n):
            fmu.instantiate()
            fmu.slave.fmi2FreeInstance(fmu.slave.component)  # keeps the library loaded

    cycle(50)  # allocator and interpreter warm-up
    before = heap_in_use()
    cycle(1000)
    grown = heap_in_use() - before
    fmu.instantiate()
    fmu.close()
    # The smallest leak, the instance name, would hold >= 32 bytes per cycle: 32 kB in all.
    assert grown < 16_000, f"the heap grew by {grown} bytes over 1000 instances"
