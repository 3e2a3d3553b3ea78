"""The redistributed demand (docs/human_fmu.md) against the saturation bound of the studies: no
element at u >= 0.99 for more than 2 % of a drilling run, measured from the run's recorded u."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import master
from master.fmu import declaration
from master.paper import analysis

SCENARIOS = Path(__file__).resolve().parents[3] / "scenarios"
BOUND = 0.02
MUSCLES = declaration.load(SCENARIOS.parent / "fmu_sources/human/model.yaml").names("muscle")


def saturated(name: str) -> dict[str, float]:
    """The muscles at u >= 0.99 for more than BOUND of the scenario's recorded samples [%]."""
    result = master.run_file(SCENARIOS / f"{name}.yaml")
    assert result.completed
    share = np.mean(result.vector("human.u") >= analysis.SATURATED, axis=0)
    return {MUSCLES[i]: round(100 * share[i], 1) for i in np.nonzero(share > BOUND)[0]}


@pytest.mark.slow
def test_without_the_exoskeleton_no_element_saturates():
    over = saturated("drilling_without_exoskeleton_redistributed")
    assert not over, f"saturated more than 2 % of the time [%]: {over}"


@pytest.mark.slow
def test_with_the_exoskeleton_only_trap_upper_saturates():
    """With the exoskeleton the static optimum at the start posture already needs trap_upper at
    u = 1 (docs/studies.md), so the bound cannot hold for it; every other element keeps it."""
    over = saturated("drilling_redistributed")
    assert set(over) == {"trap_upper"}, over
