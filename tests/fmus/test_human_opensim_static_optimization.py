"""The OpenSim referee of the drilling task (fmu_sources/human/opensim_static_optimization.py): DAS4
posed in OpenSim carries the loads the human model carries, and its lumped variant is the model's
lumping. Run where OpenSim 4.6 and DAS4 are at hand."""

from __future__ import annotations

import numpy as np
import pytest

from master.paper import muscle
from master.paper import opensim_comparison as oc
from master.paper.human_plant import HumanPlant
from tests.fmus.test_human_geometry import CONVERTER, MAPPING, OSIM, _load, needs_osim

SCRIPT = _load("opensim_static_optimization")


@pytest.mark.slow
@needs_osim
def test_das4_posed_for_the_task_needs_the_muscle_torques_the_model_needs():
    pytest.importorskip("opensim")
    reference = oc.load("drilling_without_exoskeleton")
    parameters = oc.human_parameters(reference.name)
    girdle = HumanPlant(parameters).girdle_forces(reference.q, reference.qd)
    job = SCRIPT.Task(reference.name, reference.time, reference.q, reference.qd, reference.qdd,
                      reference.wrench, girdle, parameters, np.arange(len(reference.time)))
    tau = SCRIPT.inverse_dynamics(job, OSIM, MAPPING)
    difference = np.abs(SCRIPT.load_difference(job, tau))
    # the drill, the hand wrench and the girdle's forces load both models alike; OpenSim's spline of
    # these 0.1 s samples differs from the recorded accelerations where the process wrench steps (the
    # hand wrench left out of OpenSim doubles the median and triples the 90th percentile)
    assert np.abs(tau).max() > 20.0
    assert np.median(difference) < 0.1
    assert np.percentile(difference, 90) < 1.0


@needs_osim
def test_das4_lumped_is_the_models_elements():
    pytest.importorskip("opensim")
    model = SCRIPT.das4_model(OSIM, MAPPING, {}, 0.01, lumped=True)
    plant = HumanPlant()
    muscles = model.getMuscles()
    assert sorted(muscles.get(i).getName() for i in range(muscles.getSize())) == sorted(plant.muscle_names)
    np.testing.assert_allclose([muscles.get(name).getMaxIsometricForce() for name in plant.muscle_names],
                               plant.muscles.f_max)
    np.testing.assert_allclose([muscles.get(name).getTendonSlackLength() for name in plant.muscle_names],
                               plant.muscles.l_slack)
    full = SCRIPT.das4_model(OSIM, MAPPING, {}, 0.01)
    assert full.getMuscles().getSize() == 143


@needs_osim
@pytest.mark.parametrize("name", oc.SCENARIOS)
def test_the_passive_references_path_forces_are_das4s_passive_fibre_forces(name):
    # the committed reference with passive fibre forces (--passive): each DAS4 muscle's path force in
    # OpenSim's dynamics, at the musculotendon length OpenSim gives it at every sample, against DAS4's
    # passive curve along the tendon with a rigid tendon, as the human model's muscle law evaluates it
    # with DAS's parameters (master/paper/muscle.py, itself checked against OpenSim's muscles)
    reference = oc.load(name, passive=True)
    das4 = [CONVERTER.read_osim(OSIM).muscles[m] for m in reference.muscles]
    n = len(das4)
    parameters = muscle.MuscleParameters(
        f_max=np.array([p.fmax for p in das4]), l_opt=np.array([p.optimal_fibre_length for p in das4]),
        l_slack=np.array([p.tendon_slack_length for p in das4]), pennation=np.array([p.pennation for p in das4]),
        v_max=np.ones(n), passive_slack=np.array([p.passive_slack for p in das4]),
        curves=np.array([p.curves for p in das4]), fibre_damping=np.zeros(n))
    expected = muscle.capacity(parameters, reference.length, np.zeros_like(reference.length)).passive
    np.testing.assert_allclose(reference.fmax, parameters.f_max)
    error = np.abs(reference.passive_force - expected).max(axis=0) / parameters.f_max
    # twice the script's own tolerance: the committed lengths and forces carry six digits, and the
    # passive spline is the model's (scaled to each muscle's passive slack) rather than OpenSim's
    assert error.max() <= 2 * SCRIPT.PASSIVE_TOLERANCE, reference.muscles[int(np.argmax(error))]
    # the task stretches them: DAS4's muscles pull about a kilonewton passively at every sample
    assert reference.passive_force.sum(axis=1).min() > 900


@pytest.mark.slow
@needs_osim
def test_the_passive_path_forces_are_opensims_muscles_passive_force_with_a_rigid_tendon():
    # the Ligament beside each muscle against OpenSim's own muscle in equilibrium at activation 0
    # with its tendon made rigid, at the committed reference's postures one a second
    pytest.importorskip("opensim")
    assert SCRIPT.check_passive("drilling", OSIM, MAPPING, oc.REFERENCE_DIR)
