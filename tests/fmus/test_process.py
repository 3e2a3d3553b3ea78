"""process.fmu: the drilling schedule of eq. (15)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

PAPER_WRENCH = np.array([0, 0, -10.0, 0, 0, -2.0])  # in the task frame
# The default task frame has its z axis along the drilling direction, world +x.
WORLD_WRENCH = np.array([-10.0, 0, 0, -2.0, 0, 0])


def run(fmu, times):
    """F_Ee at each communication point of the given (possibly uneven) time grid."""
    out = [fmu["F_Ee"]]
    for t0, t1 in zip(times[:-1], times[1:]):
        fmu.step(t1 - t0)
        out.append(fmu["F_Ee"])
    return np.array(out)


def expected(t, t_contact=(2.0, 6.0), t_depth=(3.5, 7.5)):
    on = any(t1 <= t < t2 for t1, t2 in zip(t_contact, t_depth))
    return WORLD_WRENCH * on


def test_default_schedule_at_and_around_every_switch(open_fmu):
    fmu = open_fmu("process").initialize()
    eps = 1e-4
    switches = [2.0, 3.5, 6.0, 7.5]
    times = sorted({0.0, 10.0, *switches, *(s - eps for s in switches), *(s + eps for s in switches)})
    for t, wrench in zip(times, run(fmu, times)):
        np.testing.assert_allclose(wrench, expected(t), atol=1e-12, err_msg=f"t = {t}")


def test_steps_that_straddle_a_switch_sample_at_their_communication_points(open_fmu):
    """With h = 0.3 s no point lands on 2.0 or 3.5: the wrench switches at 2.1 and 3.6."""
    fmu = open_fmu("process").initialize()
    times = np.round(np.arange(0, 9.01, 0.3), 12)
    wrenches = run(fmu, times)
    on = [t for t, w in zip(times, wrenches) if w[0] != 0]
    assert on[0] == pytest.approx(2.1) and max(t for t in on if t < 5) == pytest.approx(3.3)
    for t, w in zip(times, wrenches):
        np.testing.assert_allclose(w, expected(t), atol=1e-12)


def test_task_frame_rotation(open_fmu):
    fmu = open_fmu("process")
    R = Rotation.from_euler("xyz", [0.3, -0.5, 1.2])
    x, y, z, w = R.as_quat()
    fmu["task_orientation"] = [w, x, y, z]
    fmu.initialize()
    fmu.step(2.5)
    np.testing.assert_allclose(fmu["F_Ee"][:3], R.apply([0, 0, -10.0]), atol=1e-12)
    np.testing.assert_allclose(fmu["F_Ee"][3:], R.apply([0, 0, -2.0]), atol=1e-12)
    assert fmu["drilling"]


def test_rise_time_ramps_the_wrench(open_fmu):
    fmu = open_fmu("process")
    fmu["rise_time"] = 0.2
    fmu.initialize()
    fmu.step(2.05)
    np.testing.assert_allclose(fmu["F_Ee"], 0.25 * WORLD_WRENCH, atol=1e-12)
    fmu.step(0.5)
    np.testing.assert_allclose(fmu["F_Ee"], WORLD_WRENCH, atol=1e-12)


def test_cycles_out_of_order_are_rejected(open_fmu):
    fmu = open_fmu("process")
    fmu["t_contact"] = [2.0, 3.0, 0, 0, 0, 0, 0, 0]
    fmu["t_depth"] = [3.5, 7.5, 0, 0, 0, 0, 0, 0]
    with pytest.raises(Exception):
        fmu.initialize()
    assert any("before cycle 1 ends" in m for m in fmu.messages)
