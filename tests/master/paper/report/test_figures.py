"""master/paper/report/figures.py's figures draw the data they are about: each figure is taken as it is saved
and its lines and bars are compared with the synthetic runs' known values (an empty, blank or
shifted figure fails here, whatever its image size)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from master.paper.report import figures
from master.paper.synergies import Synergies
from tests.master.paper.synthetic_results import TIMES, drilling_run, stiffness_run


@pytest.fixture
def drawn(monkeypatch):
    """The figures saved during a test, as matplotlib figures (not closed)."""
    saved = []

    def keep(fig, path):
        saved.append(fig)
        return path

    monkeypatch.setattr(figures, "_save", keep)
    return saved


def bar_heights(ax) -> np.ndarray:
    return np.array([patch.get_height() for patch in ax.patches])


def test_fig9_draws_the_desired_and_simulated_latent_coordinates_and_the_wrench(tmp_path, drawn):
    run = drilling_run(tmp_path, "exo")
    figures.figure_latent_tracking(run, 2, tmp_path / "fig09.png")
    axes = drawn[0].axes
    for i in range(2):
        desired, simulated = axes[i].lines
        np.testing.assert_array_equal(simulated.get_xdata(), TIMES)
        expected_desired = np.cos(2 * np.pi * TIMES) if i == 0 else np.zeros_like(TIMES)
        # The table file holds six digits (demonstration.write_table); a shift by one sample
        # would be 0.06 off.
        np.testing.assert_allclose(desired.get_ydata(), expected_desired, atol=2e-6)
        np.testing.assert_allclose(simulated.get_ydata(), expected_desired + 0.02, atol=1e-12)
    (force,), (moment,) = axes[2].lines, axes[3].lines    # only F_z and M_z act, apart
    drilling = (TIMES >= 0.2) & (TIMES < 0.5)
    np.testing.assert_array_equal(force.get_ydata(), np.where(drilling, -10.0, 0.0))
    np.testing.assert_array_equal(moment.get_ydata(), np.where(drilling, -2.0, 0.0))


def test_fig10_draws_each_muscles_effort_per_case(tmp_path, drawn):
    cases = {(True, True): drilling_run(tmp_path, "exo", effort=1.0),
             (False, True): drilling_run(tmp_path, "alone", exoskeleton=False, effort=2.0)}
    figures.figure_effort(cases, tmp_path / "fig10.png")
    bars = bar_heights(drawn[0].axes[0])
    muscles = np.arange(42, dtype=float)       # ξ_k = effort * k at the end of the run
    np.testing.assert_allclose(bars, np.concatenate([1.0 * muscles, 2.0 * muscles]), rtol=1e-12)


def test_fig11_draws_the_demonstration_and_the_joint_angles(tmp_path, drawn):
    run = drilling_run(tmp_path, "exo", joint_offset=0.01)
    figures.figure_joints({"latent": run}, [f"J{j}" for j in range(1, 13)], tmp_path / "fig11.png")
    for j, ax in enumerate(drawn[0].axes[:12]):
        demonstration, simulated = ax.lines
        q = 0.1 * (j + 1) * np.sin(2 * np.pi * TIMES)
        np.testing.assert_allclose(demonstration.get_ydata(), np.degrees(q), rtol=1e-5, atol=1e-9)
        np.testing.assert_allclose(simulated.get_ydata(), np.degrees(q + 0.01), atol=1e-9)


def test_fig6_draws_each_stiffness_offset_and_its_peak(tmp_path, drawn):
    runs = [stiffness_run(tmp_path, "k1", 1000.0, 0.010), stiffness_run(tmp_path, "k2", 5000.0, 0.004)]
    figures.figure_stiffness(runs, tmp_path / "fig06.png")
    top, left = drawn[0].axes[:2]
    for line, peak in zip(top.lines, (0.010, 0.004)):
        np.testing.assert_allclose(line.get_ydata(), 1000 * peak * np.abs(np.sin(np.pi * TIMES)),
                                   atol=1e-12)
    k_t, offsets = left.lines[0].get_data()
    np.testing.assert_array_equal(k_t, [1000.0, 5000.0])
    # The peak while moving (from t = 0.3 s on) is at t = 0.5 s: the peak offset itself.
    np.testing.assert_allclose(offsets, [10.0, 4.0], rtol=1e-9)


def test_fig6_as_the_paper_plots_it_draws_the_hand_and_each_handle_along_y(tmp_path, drawn):
    runs = [stiffness_run(tmp_path, "k2", 5000.0, 0.004), stiffness_run(tmp_path, "k1", 1000.0, 0.010)]
    figures.figure_stiffness_paper(runs, tmp_path / "fig06_paper_y.png")
    hand, *handles = drawn[0].axes[0].lines
    y = np.where(TIMES > 0.3, -0.19, -0.2)     # the hand moves 1 cm along y at t = 0.3 s
    np.testing.assert_allclose(hand.get_ydata(), y, atol=1e-12)
    for line, peak in zip(handles, (0.010, 0.004)):   # the softest first
        np.testing.assert_allclose(line.get_ydata(), y - peak * np.sin(np.pi * TIMES), atol=1e-12)


def test_fig8_draws_each_directions_variance_and_the_reconstruction_error(drawn, tmp_path):
    explained = np.array([0.6, 0.3, 0.08, 0.02])
    rmse = np.array([0.02, 0.01, 0.002, 0.0])            # all four directions: exact
    synergies = Synergies(joints=["a", "b", "c", "d"], W=np.eye(4)[:, :2], q_bar=np.zeros(4),
                          threshold=0.85, explained=explained, rmse=rmse, max_error=rmse)
    figures.figure_pca(synergies, tmp_path / "fig08.png")
    variance, error = drawn[0].axes
    np.testing.assert_allclose(bar_heights(variance), 100 * explained, rtol=1e-12)
    np.testing.assert_allclose(variance.lines[0].get_ydata(), 100 * np.cumsum(explained), rtol=1e-12)
    line, inexact, exact = error.lines
    floor = 0.5 * np.degrees(0.002)                      # the exact error on the axis's floor
    np.testing.assert_allclose(line.get_ydata(), np.append(np.degrees(rmse[:3]), floor), rtol=1e-12)
    np.testing.assert_allclose(inexact.get_ydata(), np.degrees(rmse[:3]), rtol=1e-12)
    np.testing.assert_array_equal(exact.get_xdata(), [4])


def test_the_shoulders_figure_draws_each_runs_joint_reaction_and_its_angle(tmp_path, drawn):
    runs = [drilling_run(tmp_path, "exo", gh_peak=800.0),
            drilling_run(tmp_path, "alone", exoskeleton=False, gh_peak=2000.0)]
    figures.figure_shoulder(runs, tmp_path / "fig_shoulder_stability.png")
    force, angle = drawn[0].axes
    rising = TIMES / TIMES.max()
    for line, peak in zip(force.lines, (800.0, 2000.0)):
        np.testing.assert_allclose(line.get_ydata(), peak * rising, rtol=1e-12)
    *reactions, rim_low, rim_high = angle.lines
    for line in reactions:
        np.testing.assert_allclose(line.get_ydata(), 50.0 * rising, rtol=1e-12)
    assert (rim_low.get_ydata()[0], rim_high.get_ydata()[0]) == (38.55, 44.37)


def test_the_static_optimum_beside_fig10_draws_both_efforts_and_the_correlation(tmp_path, drawn):
    xi_static = np.linspace(0.0, 4.1, 42)
    correlation = np.linspace(-1.0, 1.0, 42)
    correlation[3] = np.nan                                 # a muscle that does not vary: 0 drawn
    table = pd.DataFrame({"muscle": [f"m{i}" for i in range(42)], "xi_static": xi_static,
                          "peak_u_static": 0.5, "xi_controller": 2 * xi_static,
                          "correlation": correlation})
    figures.figure_static_optimum({(True, True): table}, tmp_path / "fig10_static_optimum.png")
    effort, corr = drawn[0].axes
    np.testing.assert_allclose(bar_heights(effort), np.concatenate([2 * xi_static, xi_static]),
                               rtol=1e-12)
    np.testing.assert_allclose(bar_heights(corr), np.nan_to_num(correlation), rtol=1e-12)


def test_the_rhythm_figure_draws_the_demonstration_the_run_and_the_regression(tmp_path, drawn):
    import mujoco

    from master.paper.demonstration import DEFAULT_MODEL
    from master.paper.shoulder_rhythm import upward_rotation

    run = drilling_run(tmp_path, "exo", joint_offset=0.01)
    figures.figure_rhythm(run, tmp_path / "fig_rhythm.png")
    demonstration, simulated, regression = drawn[0].axes[0].lines
    model = mujoco.MjModel.from_xml_path(str(DEFAULT_MODEL))
    q = np.column_stack([0.1 * (j + 1) * np.sin(2 * np.pi * TIMES) for j in range(12)])
    for line, posture in ((demonstration, q), (simulated, q + 0.01)):
        elevation, upward = upward_rotation(model, posture, q[0])
        np.testing.assert_allclose(line.get_xdata(), np.degrees(elevation), rtol=1e-5, atol=1e-9)
        np.testing.assert_allclose(line.get_ydata(), np.degrees(upward), rtol=1e-5, atol=1e-9)
    # The regression, at the demonstration's elevations, starts from the demonstration's start.
    np.testing.assert_array_equal(regression.get_xdata(), demonstration.get_xdata())
    assert regression.get_ydata()[0] == pytest.approx(demonstration.get_ydata()[0], abs=1e-9)
    assert np.ptp(regression.get_ydata()) > 1.0   # deg: it follows the elevation
