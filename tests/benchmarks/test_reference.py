"""benchmarks/reference.py: the C reference loop makes the master's Gauss-Seidel calls.

At a communication step equal to the internal step the loop and the master take the same steps with
the same exchanged values, so their records must agree to the last bit; a loop that skipped an
exchange, stepped in another order or interpolated the trajectory table differently would not.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from master import scenario, simulation

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))

import reference  # noqa: E402

SCENARIO = ROOT / "scenarios" / "drilling.yaml"
SHORT = ["stop=0.3", "record.interval=0.01", "record.variables=[human.q_H, human.hand_pose, "
         "exoskeleton.q_E, coupling.F_Hc]"]


def test_reference_loop_reproduces_the_master_gauss_seidel_step():
    system = scenario.bind(scenario.load(SCENARIO, SHORT))
    master = simulation.run(system)
    assert master.completed, master.message
    ref = reference.run(system)
    assert ref.steps == master.statistics["steps"] == 300
    for name in ("human.q_H", "human.hand_pose", "exoskeleton.q_E", "coupling.F_Hc"):
        np.testing.assert_array_equal(ref.vector(name), master.vector(name), err_msg=name)
    np.testing.assert_array_equal(ref.data[:, 0], master.frame["time"])
    # The run moves: the hand travels, the coupling carries force.
    assert np.ptp(ref.vector("human.hand_pose")[:, :3], axis=0).max() > 1e-4
    assert np.abs(ref.vector("coupling.F_Hc")).max() > 0.1


def test_a_recording_interval_off_the_step_is_refused():
    system = scenario.bind(scenario.load(SCENARIO, ["stop=0.01", "record.interval=0.0015"]))
    with pytest.raises(ValueError, match="not a multiple of the step"):
        reference.run(system, 1e-3)
