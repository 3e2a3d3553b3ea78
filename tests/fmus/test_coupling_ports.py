"""The stiff coupling against the exoskeleton: implicit ports keep the paper's stiffness stable.

The hand is replaced by a fixed anchor pose near the handle; the exoskeleton (gravity compensation)
and coupling.fmu are stepped Gauss-Seidel at a 1 ms communication step, as the master does.
"""

import numpy as np
import pytest


def couple_to_anchor(open_fmu, implicit: bool, steps: int = 500, h: float = 1e-3):
    exo = open_fmu("exoskeleton").initialize()
    coupling = open_fmu("coupling").initialize()
    anchor = exo["handle_pose"].copy()
    anchor[:3] += [0.004, -0.003, 0.002]
    coupling["hand_pose"], coupling["hand_twist"] = anchor, np.zeros(6)
    offsets = []
    for _ in range(steps):
        coupling["handle_pose"], coupling["handle_twist"] = exo["handle_pose"], exo["handle_twist"]
        exo["F_Ec"] = coupling["F_Ec"]
        if implicit:
            exo["K_Ec"], exo["D_Ec"] = coupling["port_stiffness"], coupling["port_damping"]
        exo.step(h)
        offsets.append(np.linalg.norm(coupling["r"]))
    return np.array(offsets), coupling


def test_paper_stiffness_is_stable_with_implicit_ports(open_fmu):
    offsets, coupling = couple_to_anchor(open_fmu, implicit=True, steps=1000)
    assert np.all(np.isfinite(offsets))
    # With exact gravity compensation the handle settles onto the anchor (5.4 mm away at the
    # start), without oscillating.
    assert offsets[-1] < 1e-4
    assert np.all(np.diff(offsets[-300:]) < 1e-9), "the offset does not decay monotonically"
    assert np.abs(coupling["phi"]).max() < np.radians(0.01)


def test_explicit_exchange_at_the_paper_stiffness_diverges(open_fmu):
    with pytest.raises(Exception):
        couple_to_anchor(open_fmu, implicit=False)
