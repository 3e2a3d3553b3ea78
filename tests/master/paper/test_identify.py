"""master.paper.identify (``exocosim identify``) and the files of master.paper.demonstration."""

from __future__ import annotations

import numpy as np
import pytest

import master
from master import cli
from master.paper import demonstration, identify
from master.paper.synergies import Synergies, pca

needs_human = pytest.mark.skipif(not demonstration.DEFAULT_MODEL.is_file(),
                                 reason="human model not built yet")


@needs_human
def test_identify_writes_a_table_and_synergies_that_agree(tmp_path, capsys):
    code = cli.main(["identify", "--output", str(tmp_path), "--dt", "0.05"])
    assert code == 0
    assert "s = " in capsys.readouterr().out
    table = demonstration.read_table(tmp_path / demonstration.DEMO_FILE)
    latent = demonstration.read_table(tmp_path / demonstration.LATENT_FILE)
    synergies = Synergies.load(tmp_path / demonstration.SYNERGY_FILE)
    assert len(table) == 201 and table["time"].iloc[-1] == pytest.approx(10.0)
    q = table[[f"q_demo[{i}]" for i in range(1, 13)]].to_numpy()
    qd = table[[f"qd_demo[{i}]" for i in range(1, 13)]].to_numpy()
    hand = table[[f"hand_path[{i}]" for i in range(1, 4)]].to_numpy()
    assert hand.shape == (201, 3) and np.all(np.isfinite(hand))
    # the rates are those of the tabulated angles (to the table's six digits)
    np.testing.assert_allclose(qd, np.gradient(q, table["time"], axis=0, edge_order=2), atol=2e-4)
    # the synergy file is the PCA of exactly this table
    again = pca(q)
    np.testing.assert_allclose(synergies.q_bar, again.q_bar, atol=1e-5)
    np.testing.assert_allclose(synergies.explained, again.explained, atol=1e-5)
    np.testing.assert_allclose(np.abs(synergies.W.T @ again.directions[:, :synergies.s]),
                               np.eye(synergies.s), atol=1e-4)
    # s is the smallest dimension that explains the default share
    s, share = synergies.s, identify.DEFAULT_THRESHOLD
    assert synergies.cumulative[s - 1] >= share and (s == 1 or synergies.cumulative[s - 2] < share)
    # the latent table is the demonstration projected: q_L = W^T (q - q̄), zero beyond s
    q_latent = latent[[f"q_L[{i}]" for i in range(1, 13)]].to_numpy()
    qd_latent = latent[[f"qd_L[{i}]" for i in range(1, 13)]].to_numpy()
    np.testing.assert_allclose(latent["time"], table["time"])
    np.testing.assert_allclose(q_latent[:, :s], (q - synergies.q_bar) @ synergies.W, atol=1e-5)
    np.testing.assert_allclose(qd_latent[:, :s], qd @ synergies.W, atol=1e-5)
    assert np.all(q_latent[:, s:] == 0) and np.all(qd_latent[:, s:] == 0)
    # and maps back to the demonstration within the reconstruction error of s directions
    np.testing.assert_allclose(synergies.to_joint(q_latent[:, :s]), q,
                               atol=synergies.max_error[s - 1] + 1e-5)


@pytest.mark.parametrize("arguments, message", [
    (["--model", "none.xml"], "human model not found"),
    pytest.param(["--depth", "-0.01"], "drilling path: depth", marks=needs_human),
    pytest.param(["--threshold", "0"], "variance threshold must be in", marks=needs_human),
])
def test_bad_parameters_are_a_one_line_error(tmp_path, capsys, arguments, message):
    code = cli.main(["identify", "--output", str(tmp_path), "--dt", "0.5", *arguments])
    assert code == 2
    error = capsys.readouterr().err
    assert error.startswith(f"exocosim identify: {message}") and error.count("\n") == 1


@needs_human
def test_scenario_fragment_binds_to_the_human_fmu(tmp_path):
    """A scenario extending the written fragment is valid for the human FMU: variable names, the
    12 x 12 W, and the latent table's columns all fit its interface."""
    from master.cosim import scenario

    assert cli.main(["identify", "--output", str(tmp_path), "--dt", "0.5"]) == 0
    (tmp_path / "run.yaml").write_text(
        f"extends: {demonstration.SCENARIO_FILE}\nfmus: {{human: human, exoskeleton: exoskeleton}}\n"
        "connections: []\ninitialization: []\nstop: 1.0\nstep: 0.001\n")
    system = master.bind(scenario.load(tmp_path / "run.yaml"))
    settings = {str(s.port): s.values for s in system.settings}
    synergies = Synergies.load(tmp_path / demonstration.SYNERGY_FILE)
    assert settings["human.s"] == [synergies.s]
    np.testing.assert_allclose(np.reshape(settings["human.W"], (12, 12))[:, :synergies.s],
                               synergies.W, atol=1e-9)
    assert {str(t.target) for t in system.tables} == {"human.q_Ld", "human.qd_Ld"}
    table = demonstration.read_table(tmp_path / demonstration.DEMO_FILE)
    np.testing.assert_allclose(settings["exoskeleton.q_E0"],
                               table[[f"q_E_demo[{i}]" for i in range(1, 7)]].iloc[0], atol=1e-6)
    assert settings["exoskeleton.ik_orientation_weight"] == [0.0]


@needs_human
def test_hand_turns_with_the_exoskeleton_handle(tmp_path):
    """The demonstration's hand orientation is the handle's rotation from the start applied to the
    rest orientation (recomputed here with scipy from the tabulated exoskeleton postures), and the
    human's hand follows it within 0.5 deg; the exoskeleton keeps 5 deg from its stops."""
    from scipy.spatial.transform import Rotation

    demo, _ = demonstration.identify(demonstration.DEFAULT_MODEL, tmp_path, 0.99, 0.1)
    exoskeleton = demonstration.exoskeleton_ik()
    to_scipy = [1, 2, 3, 0]
    handle = Rotation.from_quat([exoskeleton.handle_pose(q)[1][to_scipy] for q in demo.q_E])
    expected = handle * handle[0].inv() * Rotation.from_quat(demo.hand_orientation[0][to_scipy])
    planned = Rotation.from_quat(demo.hand_orientation[:, to_scipy])
    assert np.max((planned * expected.inv()).magnitude()) < 1e-9
    assert np.degrees(np.max((planned * planned[0].inv()).magnitude())) > 3   # it does turn
    assert np.degrees(demo.orientation_error.max()) < 0.5
    assert demo.position_error.max() < 1e-3 and demo.handle_position_error.max() < 1e-5
    ranges, margin = exoskeleton.model.jnt_range, np.radians(5) - 1e-12
    assert np.all(demo.q_E >= ranges[:, 0] + margin) and np.all(demo.q_E <= ranges[:, 1] - margin)
