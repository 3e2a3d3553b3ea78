"""exocosim's static optimum against OpenSim 4.6's StaticOptimization on DAS4 for the drilling task
(committed reference, fmu_sources/human/opensim_static_optimization/): the grouping of DAS4's muscles
into the model's elements, the referee's own solution, and the correlation of ξ across elements."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from master.paper import opensim_comparison as oc
from master.paper.human_plant import HumanPlant

TARGET = 0.9   # correlation of ξ across the 42 elements


@pytest.fixture(scope="module")
def references() -> dict:
    return {name: oc.load(name) for name in oc.SCENARIOS}


@pytest.fixture(scope="module")
def comparisons(references) -> dict:
    return {name: oc.compare(reference) for name, reference in references.items()}


@pytest.fixture(scope="module")
def passive_references() -> dict:
    return {name: oc.load(name, passive=True) for name in oc.SCENARIOS}


@pytest.fixture(scope="module")
def passive_comparisons(passive_references) -> dict:
    return {name: oc.compare(reference) for name, reference in passive_references.items()}


def test_a_reference_at_some_of_its_samples_keeps_them_and_refuses_others(references):
    reference = references["drilling"]
    part = reference.at(reference.time[[0, 10, 20]])
    np.testing.assert_array_equal(part.u, reference.u[[0, 10, 20]])
    np.testing.assert_array_equal(part.u_lumped.to_numpy(), reference.u_lumped.to_numpy()[[0, 10, 20]])
    with pytest.raises(ValueError, match="not all of the times"):
        reference.at(np.array([0.05]))


def test_each_element_carries_the_fmax_of_the_das4_muscles_it_stands_for(references):
    plant = HumanPlant()
    reference = references["drilling"]
    owner = np.asarray(reference.element_of)
    group = np.array([reference.fmax[owner == name].sum() for name in plant.muscle_names])
    np.testing.assert_allclose(plant.muscles.f_max, group, rtol=2e-4)


def test_an_elements_activation_is_its_muscles_fmax_weighted_mean(references):
    reference = references["drilling_without_exoskeleton"]
    u = reference.element_activation(["delt_ant"])[:, 0]
    members = [i for i, e in enumerate(reference.element_of) if e == "delt_ant"]
    by_hand = sum(reference.fmax[i] * reference.u[:, i] for i in members) / sum(reference.fmax[i] for i in members)
    np.testing.assert_allclose(u, by_hand)
    assert len(members) == 4   # delt_clav_1 to _4


def test_the_referee_solves_the_task_with_its_muscles(references):
    # OpenSim's reserves cost (r / r_0)^2 as exocosim's do: a solution that leans on them would
    # compare a muscle pattern with torque generators
    for reference in references.values():
        assert np.abs(reference.reserve).max() < 1e-3
        assert reference.u.min() >= 0 and reference.u.max() <= 1


def test_referee_carries_the_drill_on_the_shoulder(references):
    # the drill in the hand (4.2 kg, half a metre from the shoulder) loads the glenohumeral joint:
    # OpenSim's GH force without the exoskeleton is well above that with it at every sample, and
    # several times it on average
    with_, without = (np.linalg.norm(references[n].gh, axis=1) for n in oc.SCENARIOS)
    assert (without > 1.5 * with_).all()
    assert without.mean() > 2.5 * with_.mean()


def test_effort_correlates_with_opensims_without_the_exoskeleton(comparisons):
    assert comparisons["drilling_without_exoskeleton"].correlation >= TARGET


@pytest.mark.xfail(strict=True, reason="like with like, OpenSim's StaticOptimization with DAS4's passive fibre "
                   "forces in its dynamics: 0.56 with, 0.71 without the exoskeleton (against OpenSim's without "
                   "them 0.11 and 0.93). DAS4's 143 muscles pull the girdle passively 2.4-3.2 times as hard as the "
                   "model's 42 elements (SC_y, SC_z, AC_y); OpenSim's optimizer finds no solution at any sample, "
                   "saturates 4-40 muscles and needs girdle reserves up to 7.5 N m. On DAS4 lumped into the "
                   "elements with their passive forces OpenSim agrees with the model to 0.996 (docs/human_model.md)")
@pytest.mark.parametrize("name", oc.SCENARIOS)
def test_effort_correlates_with_opensims_with_the_passive_forces(passive_comparisons, name):
    # like with like: both static optima with the muscles' passive fibre forces
    assert passive_comparisons[name].correlation >= TARGET


def test_without_passive_force_in_opensim_the_exoskeletons_gap_is_the_passive_force(comparisons):
    # OpenSim's StaticOptimization as OpenSim defines it has no passive fibre force: with the
    # exoskeleton the model's passive forces set its pattern (0.11), without them it is OpenSim's
    assert comparisons["drilling"].correlation < 0.5
    assert comparisons["drilling"].correlations()["exocosim active / OpenSim"] > 0.85


@pytest.mark.parametrize("name", oc.SCENARIOS)
def test_the_model_recruits_as_das4_lumped_with_its_passive_forces_in_opensim(passive_comparisons, name):
    # the same problem (passive fibre forces in the dynamics) on DAS4 reduced to the model's 42
    # elements in OpenSim: what is left between the two is the conversion to MuJoCo and the curves
    assert passive_comparisons[name].correlations()["exocosim / OpenSim lumped"] >= TARGET


@pytest.mark.parametrize("name", oc.SCENARIOS)
def test_das4s_muscles_pull_the_girdle_passively_harder_than_the_models_elements(passive_references, name):
    # the cause the expected failure above names: DAS4's passive joint torques at the girdle (its
    # muscles' passive forces in OpenSim times their moment arms) against the model's at the same
    # samples, for the sterno- and acromioclavicular joints the scapular muscles cross most
    reference = passive_references[name]
    das4, times = oc.das4_passive_torque(reference)
    plant = HumanPlant(oc.human_parameters(name))
    ours = reference.at(times)
    states = plant.along(ours.q, ours.qd, ours.qdd, ours.wrench)
    model = np.einsum("kmj,km->kj", states.J_M, states.capacity.passive)
    for joint in ("SC_y", "SC_z", "AC_y"):
        j = plant.joint_names.index(joint)
        assert np.abs(das4[:, j].mean()) > 2 * np.abs(model[:, j].mean())


@pytest.mark.parametrize("name", oc.SCENARIOS)
def test_the_model_recruits_as_das4_lumped_into_its_elements_in_opensim(comparisons, name):
    # the same problem as OpenSim's (active force only) on DAS4 reduced to the model's 42 elements in
    # OpenSim: what is left between the two is the conversion to MuJoCo and the muscle curves
    assert comparisons[name].correlations()["exocosim active / OpenSim lumped"] >= TARGET


def test_the_causes_name_the_step_that_changes_an_elements_effort_most():
    table = {"xi_exocosim": [1.0, 0.5, 0.3], "xi_active": [0.2, 0.5, 0.3], "xi_lumped": [0.2, 0.1, 0.3],
             "xi_opensim": [0.3, 0.1, 0.25]}
    frame = pd.DataFrame(table)
    frame["difference"] = frame.xi_exocosim - frame.xi_opensim
    assert oc.causes(frame) == ["passive force", "curves, paths", ""]
    frame.loc[2, ["xi_exocosim", "xi_active", "xi_lumped"]] = 0.6
    frame["difference"] = frame.xi_exocosim - frame.xi_opensim
    assert oc.causes(frame)[2] == "lumping, parameters"


def test_gh_agreement_of_a_scaled_and_turned_force():
    opensim = np.array([[100.0, 0.0, 0.0], [0.0, 200.0, 0.0]])
    turn = np.radians(30)
    ours = np.array([[110 * np.cos(turn), 110 * np.sin(turn), 0.0], [0.0, 180.0, 0.0]])
    magnitude, angle = oc.gh_agreement(opensim, ours)
    np.testing.assert_allclose(magnitude, [0.1, -0.1])
    np.testing.assert_allclose(angle, [30.0, 0.0], atol=1e-6)


@pytest.fixture(scope="module")
def gh(references) -> dict:
    return {name: oc.compare_gh(reference) for name, reference in references.items()}


@pytest.mark.parametrize("name", oc.SCENARIOS)
def test_the_models_joint_reaction_under_opensims_activations_gives_opensims_gh_force(gh, name):
    # OpenSim's DAS4 activations, grouped into the elements, on the model's paths, posture, inertia
    # and loads: what is left is the geometry. The GH force keeps OpenSim's direction everywhere and
    # its magnitude nearly everywhere, so a difference of the model's own GH force is its recruitment
    comparison = gh[name]
    _, angle = comparison.agreement(oc.GH_GEOMETRY)
    assert angle.max() <= oc.GH_ANGLE
    assert comparison.within_target(oc.GH_GEOMETRY).mean() >= 0.95


@pytest.mark.parametrize("name", oc.SCENARIOS)
@pytest.mark.xfail(strict=True, reason="the model's 42 elements recruit differently from DAS4's muscles: "
                   "OpenSim's static optimum of DAS4 lumped into the elements overshoots OpenSim's GH force "
                   "as exocosim's does, OpenSim's DAS4 activations on the model do not (docs/human_model.md, "
                   "'Glenohumeral force')")
def test_gh_force_agrees_with_opensims_along_the_task(gh, name):
    # like with like: exocosim's static optimum without passive force, as OpenSim's StaticOptimization
    # has none, against OpenSim's JointReaction from it, at the same samples, in the world frame
    assert gh[name].within_target(oc.GH_ACTIVE).all()


def test_gh_comparison_holds_the_lumped_recruitment_responsible(gh):
    # the lumping alone (OpenSim's own static optimum of DAS4 reduced to the elements) moves the GH
    # force away from OpenSim's at least as far as exocosim's whole static optimum does, in the median
    for comparison in gh.values():
        lumped = np.median(np.abs(comparison.agreement(oc.GH_LUMPED)[0]))
        geometry = np.median(np.abs(comparison.agreement(oc.GH_GEOMETRY)[0]))
        ours = np.median(np.abs(comparison.agreement(oc.GH_ACTIVE)[0]))
        assert geometry < 0.5 * ours
        assert lumped > 0.8 * ours


def test_the_gh_force_without_muscles_carries_the_arm_and_the_drill_at_rest(references, gh):
    # at the first sample the arm is at rest and the hand free of wrench without the exoskeleton:
    # the scapula then holds up the weight of humerus, forearm, hand and drill, and nothing else
    reference = references["drilling_without_exoskeleton"]
    assert np.abs(reference.qd[0]).max() < 1e-6 and np.abs(reference.wrench[0]).max() < 1e-9
    plant = HumanPlant()
    arm = ("humerus", "ulna", "radius", "hand")
    assert [plant.m.body(b).name for b in range(plant.m.nbody)][-len(arm):] == list(arm)  # no payload body
    mass = sum(plant.m.body(name).mass[0] for name in arm) + oc.human_parameters(reference.name)["payload_mass"]
    gravity = -plant.m.opt.gravity[2]
    np.testing.assert_allclose(gh["drilling_without_exoskeleton"].inertial[0], [0, 0, mass * gravity], atol=0.05)


def test_the_elements_shares_add_up_to_the_gh_forces_difference(gh):
    # the joint reaction is affine in the element forces: the elements' shares of the difference
    # between the static optimum's GH force and that under OpenSim's activations add up to it
    for comparison in gh.values():
        direction = comparison.opensim / np.linalg.norm(comparison.opensim, axis=1, keepdims=True)
        difference = np.sum((comparison.sides[oc.GH_ACTIVE] - comparison.sides[oc.GH_GEOMETRY]) * direction, axis=1)
        assert comparison.shift.sum() == pytest.approx(difference.mean(), abs=1e-6)


def test_the_scapular_muscles_passive_force_sets_the_gap_with_the_exoskeleton(comparisons, references):
    # the cause the expected failure above names: without the passive force of the six scapular
    # elements alone the correlation with the exoskeleton is most of the way to OpenSim's problem's
    without, = oc.passive_causes(references["drilling"], [oc.GIRDLE_PASSIVE])
    shipped = comparisons["drilling"]
    assert without > shipped.correlation + 0.5
    assert without >= shipped.correlations()["exocosim active / OpenSim"] - 0.1


def test_comparison_reports_a_missing_model(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        oc.main(["--model", str(tmp_path / "missing.xml")])
    assert stop.value.code == 2
    assert "missing.xml not found" in capsys.readouterr().err
