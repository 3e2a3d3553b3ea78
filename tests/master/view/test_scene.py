"""The scene of a run: assembled from the FMUs' models, posed by the recorded joint angles."""

from __future__ import annotations

import numpy as np
import pytest

from master.view import scene as scenes
from master.view.replay import RenderError, choose_backend


@pytest.fixture(scope="module")
def scene(drilling):
    return scenes.build(drilling)


def test_the_scene_holds_both_models_the_drill_and_the_wall(scene):
    bodies = scene.body_names
    for name in ("clavicle", "scapula", "humerus", "ulna", "radius", "hand"):
        assert f"human/{name}" in bodies
    for name in [f"link{i}" for i in range(1, 8)] + ["base", "tool"]:
        assert f"exoskeleton/{name}" in bodies
    model = scene.model
    geoms = {model.geom(i).name for i in range(model.ngeom)}
    assert {"wall", "human/thorax", "human/palm", "exoskeleton/backrest",
            "exoskeleton/drill_grip"} <= geoms
    # Bones: a capsule on every human body but the hand (which has its palm).
    capsule = int(scenes.mujoco.mjtGeom.mjGEOM_CAPSULE)
    for name in ("clavicle", "scapula", "humerus", "ulna"):
        body = model.body(f"human/{name}").id
        assert np.any((model.geom_bodyid == body) & (model.geom_type == capsule)), name
    assert scene.human_qpos.size == 12 and scene.exoskeleton_qpos.size == 6
    assert scene.muscles.size == 42
    assert [model.camera(i).name for i in range(model.ncam)] == list(scenes.CAMERAS)


def test_the_scene_follows_the_recorded_joint_angles(scene, drilling):
    """Posed by q_H and q_E, the scene puts the hand H_c and the handle E_c where the FMUs
    reported them: the same models, the same kinematics."""
    q_H, q_E = drilling.vector("human.q_H"), drilling.vector("exoskeleton.q_E")
    hand, handle = drilling.vector("human.hand_pose"), drilling.vector("exoskeleton.handle_pose")
    moved = np.linalg.norm(hand[-1, :3] - hand[0, :3])
    assert moved > 0.01   # the hand moves in this part of the run
    for row in np.linspace(0, len(q_H) - 1, 7).astype(int):
        scene.pose(q_H[row], q_E[row])
        np.testing.assert_allclose(scene.site(scenes.HAND_SITE), hand[row, :3], atol=1e-9)
        np.testing.assert_allclose(scene.site(scenes.HANDLE_SITE), handle[row, :3], atol=1e-9)


def test_the_wall_is_where_the_drill_first_touches_it(scene, drilling):
    acting = np.flatnonzero(np.any(drilling.vector("process.F_Ee") != 0, axis=1))
    row = acting[0]
    scene.pose(drilling.vector("human.q_H")[row], drilling.vector("exoskeleton.q_E")[row])
    wall = scene.model.geom("wall")
    assert wall.pos[0] - wall.size[0] == pytest.approx(scene.site(scenes.TOOL_TIP_SITE)[0])


@pytest.mark.parametrize("camera", ["paper", "side"])
def test_a_rendered_site_is_where_the_camera_projects_the_recorded_hand(drilling, camera):
    """A marker drawn at the scene's hand site lands, in the rendered image, on the pixel that the
    camera's projection gives for the hand position the FMU recorded."""
    try:
        choose_backend()
    except RenderError as error:
        pytest.skip(str(error))
    import mujoco

    scene = scenes.build(drilling)
    width, height = 320, 240
    renderer = mujoco.Renderer(scene.model, height, width)
    option = mujoco.MjvOption()
    option.geomgroup[:] = 0      # only the marker
    option.sitegroup[:] = 0
    option.tendongroup[:] = 0
    row = len(drilling.frame) * 2 // 3
    scene.pose(drilling.vector("human.q_H")[row], drilling.vector("exoskeleton.q_E")[row])
    renderer.update_scene(scene.data, camera, option)
    marker = renderer.scene.geoms[renderer.scene.ngeom]
    mujoco.mjv_initGeom(marker, mujoco.mjtGeom.mjGEOM_SPHERE, np.array([0.006, 0, 0]),
                        scene.site(scenes.HAND_SITE), np.eye(3).flatten(),
                        np.array([1, 0, 1, 1], dtype=np.float32))
    renderer.scene.ngeom += 1
    image = renderer.render().astype(int)
    renderer.close()
    magenta = (image[..., 0] > 150) & (image[..., 1] < 80) & (image[..., 2] > 150)
    assert magenta.sum() > 4
    rows, columns = np.nonzero(magenta)
    seen = np.array([columns.mean() + 0.5, rows.mean() + 0.5])
    recorded = drilling.vector("human.hand_pose")[row, :3]
    expected = scenes.project(scene, camera, recorded, width, height)
    assert np.linalg.norm(seen - expected) < 1.5, (seen, expected)
