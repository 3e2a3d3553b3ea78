"""The README's main job end to end: the paper's drilling scenario through the command line."""

from pathlib import Path

import numpy as np
import pytest

from master import cli
from master.cosim import results

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "drilling.yaml"


@pytest.mark.slow
def test_main_job_writes_results_and_figures_and_starts_relaxed(tmp_path, capsys):
    assert cli.main(["run", str(SCENARIO), "--out", str(tmp_path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "10 s simulated" in out and "figures and summary" in out
    for name in ("drilling.csv", "drilling.json", "fig09_latent_tracking.png",
                 "fig10_muscle_effort.png", "fig11_joint_angles.png", "summary.md"):
        assert (tmp_path / name).stat().st_size > 0, name
    frame = results.load(tmp_path / "drilling.csv").frame
    # The exoskeleton starts with its handle at the hand: the coupling spring starts relaxed.
    first = frame.iloc[0]
    assert np.linalg.norm([first[f"coupling.F_Hc[{i}]"] for i in (1, 2, 3)]) < 1.0
    assert np.linalg.norm([first[f"coupling.r[{i}]"] for i in (1, 2, 3)]) < 1e-4
    # Muscle effort (eq. 16) only grows.
    xi = frame[[f"human.xi[{i}]" for i in range(1, 43)]].to_numpy()
    assert np.all(np.diff(xi, axis=0) >= -1e-12)
