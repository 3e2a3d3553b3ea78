"""The two-mass model of the coupling under an exchange (master/paper/coupling_stability.py):
against the exact oscillation of two masses on a spring, and against runs of the paper's system."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import master
from master.cosim import scenario, simulation
from master.paper.coupling_stability import Side, critical_stiffness, growth, step_map

ROOT = Path(__file__).resolve().parents[3]
H = 1e-3
# Effective masses at the hand and the handle in translation (kg) and rotation (kg m^2), as
# docs/coupling_and_process.md derives them from the models.
TRANSLATION = (Side(0.336, 1), Side(4.47, 4, predicts=True))
ROTATION = (Side(0.00072, 1), Side(0.0213, 4, predicts=True))


def difference_frequency(step: np.ndarray) -> float:
    """The angle per step of the slowest oscillating eigenvalue (the difference mode)."""
    eig = np.linalg.eigvals(step)
    return float(np.abs(np.angle(eig[np.abs(eig.imag) > 1e-9])).min())


@pytest.mark.parametrize("exchange, coupling, delay", [("gauss_seidel", "algebraic", 0.0),
                                                       ("jacobi", "algebraic", 0.0),
                                                       ("jacobi", "line", 2 * H)])
def test_a_soft_spring_oscillates_at_its_frequency(exchange, coupling, delay):
    """With k well below the step's limit every scheme gives the two-body frequency sqrt(k / mu),
    mu the reduced mass, to a few percent; the line does so with its delay at twice the step."""
    hand, handle = TRANSLATION
    k = 5000.0
    mu = hand.mass * handle.mass / (hand.mass + handle.mass)
    angle = difference_frequency(step_map(hand, handle, k, 0.0, H, exchange, coupling, delay))
    assert angle == pytest.approx(np.sqrt(k / mu) * H, rel=0.03)


def test_jacobi_diverges_at_the_papers_rotational_stiffness_and_gauss_seidel_does_not():
    hand, handle = ROTATION
    k_r, d_r = 163866.0, 20.0
    assert growth(step_map(hand, handle, k_r, d_r, H, "jacobi")) > 1.3
    assert growth(step_map(hand, handle, k_r, d_r, H, "gauss_seidel")) < 1
    assert critical_stiffness(hand, handle, d_r, H, "gauss_seidel") == np.inf
    # the delayed damper alone: d_r h / I is about 28
    assert growth(step_map(hand, handle, 1.0, d_r, H, "jacobi")) > 1


def test_the_line_never_grows_under_jacobi():
    for hand, handle in (TRANSLATION, ROTATION):
        for k in (1e2, 1e4, 163866.0, 1e7):
            for d in (0.0, 20.0):
                assert growth(step_map(hand, handle, k, d, H, "jacobi", "line", 2 * H)) <= 1 + 1e-9


def drilling(changes: list[str]):
    path = ROOT / "scenarios" / "drilling.yaml"
    loaded = scenario.load(path, ["algorithm.name=jacobi", "record.variables=[human.hand_pose]",
                                  *changes])
    return simulation.run(master.bind(loaded))


@pytest.mark.slow
def test_the_model_tells_which_rotational_coupling_a_jacobi_run_survives():
    """Predicted to grow (d_r = 20 at a hundredth of k_r) the run stops; predicted to decay
    (k_r = 164 N m/rad, d_r = 0.5 N m s/rad) it runs."""
    hand, handle = ROTATION
    for k_r, d_r, grows in ((1638.66, 20.0, True), (163.866, 0.5, False)):
        assert (growth(step_map(hand, handle, k_r, d_r, H, "jacobi")) > 1) == grows
        result = drilling(["stop=0.5", f"coupling.k_r=[{k_r}, {k_r}, {k_r}]",
                           f"coupling.d_r=[{d_r}, {d_r}, {d_r}]"])
        assert result.completed != grows, result.message
