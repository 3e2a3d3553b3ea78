"""FMUs as other tools export them: the hand-written stair FMU (tests/fmu_sources/stair) declares no
output dependencies, takes String and Enumeration parameters, moves its output on leaving
initialization and can end the simulation itself; and FMUs whose capabilities do not fit the run."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest

from master import cli
from master.cosim import scenario, simulation
from master.cosim.scenario import ScenarioError
from master.fmu import interface
from tests.master.conftest import bind_file, ramp_pair, rewritten_description, two_mass


# a's signals of every other FMI type, into b
SIGNALS = ["a.n -> b.n_in", "a.rising -> b.rising_in", "a.text -> b.text_in",
           "a.direction -> b.direction_in"]




def test_outputs_without_declared_dependencies_depend_on_every_input(stair_fmu):
    variables = interface.read(stair_fmu).variables
    assert variables["y"].dependencies is None and variables["y"].feedthrough
    assert variables["rate"].dependencies == [] and not variables["rate"].feedthrough


@pytest.mark.parametrize("algorithm", [{"name": "gauss_seidel"}, {"name": "jacobi"},
                                       {"name": "gauss_seidel", "native": False}])
def test_feedthrough_string_and_enumeration_parameters_and_a_jump_at_initialization(
        write_scenario, stair_fmu, algorithm):
    """Exact ramps: b.y = a.y + b.x with a.x = 1 + 0.5 - 2 t (the jump taken when initialization
    ends) and b.x = t; both algorithms see a.y of the same time since a.y feeds through."""
    system = bind_file(write_scenario, ramp_pair(stair_fmu, algorithm=algorithm))
    assert system.feedthrough == {"a"}
    result = simulation.run(system)
    assert result.completed, result.message
    t = result.frame["time"].to_numpy()
    np.testing.assert_allclose(t, np.arange(6) * 0.01, rtol=0, atol=1e-15)
    np.testing.assert_allclose(result.frame["a.x"], 1.5 - 2 * t, rtol=0, atol=1e-14)
    np.testing.assert_allclose(result.frame["b.y"], 1.5 - t, rtol=0, atol=1e-14)
    assert (result.frame["b.label_length"] == len("rising ramp")).all()
    assert (result.frame["a.label_length"] == len("stair")).all()


def test_an_algebraic_loop_of_undeclared_outputs_names_them_and_the_way_out(write_scenario,
                                                                             stair_fmu):
    data = ramp_pair(stair_fmu, connections=["a.y -> b.u", "b.y -> a.u"])
    with pytest.raises(ScenarioError, match=r"connections: algebraic loop through direct "
                       r"feedthrough: [ab].y -> [ab].u, [ab].y -> [ab].u \([ab].y, [ab].y declare "
                       r"no dependencies, .*\); state .* \(feedthrough: \{[ab].y: false\}\) or use "
                       r"algorithm jacobi"):
        bind_file(write_scenario, data)
    assert simulation.run(bind_file(write_scenario, data, ["algorithm.name=jacobi"])).completed
    stated = bind_file(write_scenario, data, ["feedthrough={b: false}"])
    assert stated.feedthrough == {"a"} and stated.order == ["b", "a"]


@pytest.mark.parametrize("native", [True, False])
def test_an_fmu_that_ends_the_simulation_ends_the_run_at_its_last_time(write_scenario, stair_fmu,
                                                                       native):
    """b ends the run in its third step; a's signals still reach it in that step (b.echo, as in
    test_integer_boolean_string_and_enumeration_connections_in_both_executors)."""
    data = ramp_pair(stair_fmu, algorithm={"name": "gauss_seidel", "native": native},
                     connections=["a.y -> b.u", *SIGNALS])
    data["parameters"]["b"]["stop_time"] = 0.0255
    result = simulation.run(bind_file(write_scenario, data))
    assert result.completed and result.message == "b ended the simulation at t = 0.0255 s"
    frame = result.frame
    np.testing.assert_allclose(frame["time"], [0, 0.01, 0.02, 0.0255], rtol=0, atol=1e-15)
    k = np.arange(4)  # mode down: rising false, direction down (2), "stair" and k pluses
    np.testing.assert_array_equal(frame["b.echo"], k + 10 * 0 + 100 * (5 + k) + 1000 * 2)
    assert frame["b.x"].iloc[-1] == pytest.approx(0.0255, abs=1e-15)
    assert frame["master.step"].iloc[-1] == pytest.approx(0.0055, abs=1e-15)
    assert result.statistics["simulated_time"] == pytest.approx(0.0255, abs=1e-15)


def test_the_command_line_notes_the_fmu_that_ended_the_run(write_scenario, stair_fmu, tmp_path,
                                                           capsys):
    data = ramp_pair(stair_fmu)
    data["parameters"]["a"]["stop_time"] = 0.03
    code = cli.main(["run", str(write_scenario(data)), "--out", str(tmp_path / "out"),
                     "--quiet"])
    assert code == 0
    assert "note: a ended the simulation at t = 0.03 s" in capsys.readouterr().err


def test_an_fmu_named_without_a_path_is_found_beside_the_scenario(write_scenario, stair_fmu,
                                                                  tmp_path):
    shutil.copy(stair_fmu, tmp_path / "Stair.fmu")
    system = bind_file(write_scenario, ramp_pair(stair_fmu, fmus={"a": "Stair", "b": "Stair"}))
    assert system.interfaces["a"].path == tmp_path / "Stair.fmu"
    with pytest.raises(ScenarioError, match=rf"fmus.a: no FMU named 'Chassis': no "
                       rf"{tmp_path}/Chassis.fmu and none in fmu_sources/"):
        bind_file(write_scenario, ramp_pair(stair_fmu, fmus={"a": "Chassis", "b": "Stair"}))


@pytest.mark.parametrize("old, new, changes, message", [
    ('fmiVersion="2.0"', 'fmiVersion="1.0"', {}, r"FMI 1.0 is not supported \(FMI 2.0 and 3.0 "
                                                 r"Co-Simulation FMUs only\)"),
    ('canSerializeFMUstate="false"', 'canSerializeFMUstate="false" needsExecutionTool="true"', {},
     "needs an external tool"),
    ('canGetAndSetFMUstate="true"', 'canGetAndSetFMUstate="false"',
     {"algorithm": {"name": "iterative"}}, "does not declare canGetAndSetFMUstate, but the "
                                           "iterative algorithm rolls every FMU back"),
    ('canHandleVariableCommunicationStepSize="true"',
     'canHandleVariableCommunicationStepSize="false"',
     {"algorithm": {"name": "jacobi", "adaptive": {"min_step": 1e-3, "max_step": 1e-2}}},
     "does not declare canHandleVariableCommunicationStepSize, but algorithm.adaptive"),
    ('canHandleVariableCommunicationStepSize="true"',
     'canHandleVariableCommunicationStepSize="false"', {"stop": 0.055},
     r"the last step is shorter; choose stop on the step grid"),
])
def test_capabilities_the_run_needs_are_checked_at_load(write_scenario, stair_fmu, tmp_path, old,
                                                        new, changes, message, capsys):
    changed = rewritten_description(stair_fmu, tmp_path / "changed.fmu", old, new)
    data = ramp_pair(stair_fmu, fmus={"a": str(changed), "b": str(stair_fmu)}, **changes)
    path = write_scenario(data)
    assert cli.main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "fmus.a: " in err and re.search(message, err), err


def test_remove_in_set_deletes_a_key_and_null_is_refused(write_scenario, tmp_path):
    (tmp_path / "push.csv").write_text("time,F[1],F[2],F[3]\n0,0,0,0\n1,1,0,0\n")
    data = two_mass(tables={"push": {"file": "push.csv", "connect": {"F": "b.wrench_ext"}}})
    path = write_scenario(data)
    assert scenario.load(path).tables
    assert scenario.load(path, ["tables=!remove"]).tables == {}
    assert scenario.load(path, ["a.m=!remove"]).parameters["a"] == {"x0": [0.1, 0.0, -0.05],
                                                                    "v0": [0.0, 0.2, 0.0]}
    for empty in ("a.m=null", "a.m=", "tables=~"):
        with pytest.raises(ScenarioError, match="empty value .* !remove"):
            scenario.load(path, [empty])
    with pytest.raises(ScenarioError, match="no a.nothing to remove"):
        scenario.load(path, ["a.nothing=!remove"])


def test_every_step_is_the_same_in_libcosim_including_the_jump_at_initialization(
        write_scenario, stair_fmu, tmp_path):
    """The exported pair in libcosim's fixed-step algorithm equals this master's jacobi at every
    communication point. libcosim observes b.y = b.u + b.x right after b's step, before the
    exchange: b.u is still the value of the step's start, which this master recorded a step
    earlier. (mode stays at its start: libcosim ignores Enumeration variables.)"""
    from master.cosim import ssp
    from tests.master.cosim.test_ssp import run_libcosim

    data = ramp_pair(stair_fmu, algorithm={"name": "jacobi"})
    del data["parameters"]["a"]["mode"]
    system = bind_file(write_scenario, data)
    ours = simulation.run(system).frame
    theirs = run_libcosim(ssp.export(system, tmp_path / "pair.ssp"), ["a.x", "a.y", "b.x", "b.y"],
                          len(ours) - 1)
    np.testing.assert_allclose(theirs[:, :3], ours[["a.x", "a.y", "b.x"]].to_numpy()[1:], rtol=0,
                               atol=1e-14)
    held = (ours["b.y"] - ours["b.x"]).to_numpy()[:-1]  # b.u over each step
    np.testing.assert_allclose(theirs[:, 3], held + ours["b.x"].to_numpy()[1:], rtol=0, atol=1e-14)
    assert ours["a.x"].iloc[0] == 1.5  # the jump is in both masters' first step


def test_a_scenario_connection_with_factor_and_offset_runs_the_same_in_libcosim(
        write_scenario, stair_fmu, tmp_path):
    """b.u = 2 a.y + 1 stated in the scenario, a rising (mode stays up: libcosim ignores
    Enumerations) as a.y = 1.5 + 2 t: this master records after the exchange,
    b.y = 2 (1.5 + 2 t) + 1 + t = 4 + 5 t; libcosim, given the exported LinearTransformation,
    observes b.y before the exchange, with b.u of the step's start: 2 (1.5 + 2 (t - h)) + 1 + t."""
    from master.cosim import ssp
    from tests.master.cosim.test_ssp import run_libcosim

    data = ramp_pair(stair_fmu, algorithm={"name": "jacobi"},
                     connections=[{"from": "a.y", "to": "b.u", "factor": 2.0, "offset": 1.0}])
    del data["parameters"]["a"]["mode"]
    system = bind_file(write_scenario, data)
    ours = simulation.run(system)
    assert ours.statistics["executor"] == "native"
    t = ours.frame["time"].to_numpy()
    np.testing.assert_allclose(ours.frame["b.y"], 4 + 5 * t, rtol=0, atol=1e-14)
    theirs = run_libcosim(ssp.export(system, tmp_path / "scaled.ssp"), ["b.y"], len(t) - 1)
    np.testing.assert_allclose(theirs[:, 0], 2 * (1.5 + 2 * t[:-1]) + 1 + t[1:], rtol=0,
                               atol=1e-14)


def test_a_factor_transforms_real_connections_only(write_scenario, stair_fmu):
    with pytest.raises(ScenarioError, match=r"connections\[0\] a.n -> b.n_in: a factor or offset "
                                            r"transforms Real values only, a.n is an Integer"):
        bind_file(write_scenario, ramp_pair(stair_fmu, connections=[
            {"from": "a.n", "to": "b.n_in", "factor": 2}]))


@pytest.mark.parametrize("falling", ["stair_fmu", "ramp3_fmu"])
def test_adaptive_steps_retry_a_refused_step_smaller_and_others_fail(write_scenario, stair_fmu,
                                                                     falling, request):
    """b refuses steps over 4 ms: the adaptive run halves 10 ms twice (state and inputs of t
    restored, so the ramps stay exact; a as the FMI 3.0 ramp3 through fmi3SetFMUState); a
    fixed-step run stops as a failure."""
    data = ramp_pair(request.getfixturevalue(falling), stair_fmu, algorithm={
        "name": "jacobi", "adaptive": {"min_step": 1e-3, "max_step": 1e-2}})
    data["parameters"]["b"]["max_step"] = 0.004
    result = simulation.run(bind_file(write_scenario, data))
    assert result.completed, result.message
    assert result.statistics["rollbacks"] == 2 and result.statistics["step_max"] == 0.0025
    t = result.frame["time"].to_numpy()
    assert t[-1] == pytest.approx(0.05)
    np.testing.assert_allclose(result.frame["a.x"], 1.5 - 2 * t, rtol=0, atol=1e-14)
    np.testing.assert_allclose(result.frame["b.y"], 1.5 - t, rtol=0, atol=1e-14)
    data["algorithm"] = {"name": "jacobi"}
    failed = simulation.run(bind_file(write_scenario, data))
    assert failed.status == "failed" and failed.message.startswith(
        "b: fmi2DoStep(t=0, h=0.01) returned Discard")


@pytest.mark.parametrize("name", ["gauss_seidel", "jacobi"])
def test_integer_boolean_string_and_enumeration_connections_in_both_executors(write_scenario,
                                                                              stair_fmu, name):
    """b.echo = n_in + 10 rising_in + 100 length(text_in) + 1000 direction_in shows what a sent at
    every communication point: its step count k, rising (mode up), its text "abc" and k pluses
    (a string that grows, and whose pointer a's next call overwrites) and direction up (1). The C
    executor takes every connection (fmi2GetString, fmi2SetBoolean, ...), and each recorded value
    equals the Python executor's."""
    frames = {}
    for native in (True, False):
        data = ramp_pair(stair_fmu, connections=SIGNALS, algorithm={"name": name, "native": native})
        data["parameters"]["a"].update(mode="up", label="abc")
        result = simulation.run(bind_file(write_scenario, data))
        assert result.completed, result.message
        assert result.statistics["executor"] == ("native" if native else "python")
        frames[native] = result.frame.drop(columns=[c for c in result.frame if
                                                    c.startswith("master.")])
    k = np.arange(len(frames[True]))
    np.testing.assert_array_equal(frames[True]["a.n"], k)
    np.testing.assert_array_equal(frames[True]["b.echo"], k + 10 * 1 + 100 * (3 + k) + 1000 * 1)
    assert (frames[True]["a.rising"] == 1).all() and (frames[True]["a.direction"] == 1).all()
    assert frames[True].equals(frames[False])


def test_enumeration_and_boolean_values_other_than_the_start_reach_the_target(write_scenario,
                                                                              stair_fmu):
    """Mode down sends false and direction down (2), which b starts without."""
    data = ramp_pair(stair_fmu, connections=SIGNALS)
    result = simulation.run(bind_file(write_scenario, data))
    assert result.completed, result.message
    k = np.arange(len(result.frame))
    np.testing.assert_array_equal(result.frame["b.echo"], k + 10 * 0 + 100 * (5 + k) + 1000 * 2)


def test_a_connection_joins_variables_of_one_type(write_scenario, stair_fmu):
    with pytest.raises(ScenarioError, match=r"connections\[0\] a.n -> b.rising_in: types differ: "
                                            r"a.n is Integer, b.rising_in is Boolean"):
        bind_file(write_scenario, ramp_pair(stair_fmu, connections=["a.n -> b.rising_in"]))


@pytest.mark.parametrize("native", [True, False])
def test_each_step_ends_on_the_next_communication_point(write_scenario, stair_fmu, native):
    """The step passed is t_{k+1} - t_k, the difference of two communication points (as FMPy
    passes it), so an FMU's own t_k + h is the master's t_{k+1} to the bit: a Reference FMU's
    fixed-step solver otherwise takes one internal step more or less where the two differ by a
    rounding. Steps of 0.1 s are not exact in binary: t_k + 0.1 and start + (k + 1) 0.1 differ."""
    data = ramp_pair(stair_fmu, stop=3.0, step=0.1, record={"variables": ["b.step_end"]},
                     algorithm={"name": "gauss_seidel", "native": native})
    result = simulation.run(bind_file(write_scenario, data))
    assert result.completed, result.message
    times, ends = result.frame["time"].to_numpy(), result.frame["b.step_end"].to_numpy()
    assert (ends[1:] == times[1:]).all(), times[1:][ends[1:] != times[1:]]


@pytest.mark.parametrize("native", [True, False])
def test_integer_and_enumeration_connect_by_their_values(write_scenario, stair_fmu, native):
    """An Enumeration output feeds an Integer input and an Integer output an Enumeration input
    (SSP: both are integers): b.n_in is a's direction (down, 2), so b.echo = n_in + 1000
    direction_in = 2 + 1000; a's step count n into b.direction_in is 0 at the start, no item of
    it, which the FMU refuses: the run fails there, naming it."""
    data = ramp_pair(stair_fmu, connections=["a.direction -> b.n_in"], stop=0.02,
                     algorithm={"name": "gauss_seidel", "native": native})
    result = simulation.run(bind_file(write_scenario, data))
    assert result.completed, result.message
    np.testing.assert_array_equal(result.frame["b.echo"], [2 + 1000 * 1] * 3)
    data["connections"] = ["a.n -> b.direction_in"]
    result = simulation.run(bind_file(write_scenario, data))
    assert result.status == "failed" and result.message.startswith("b: fmi2SetInteger returned")


def test_typed_connections_run_the_same_in_libcosim(write_scenario, stair_fmu, tmp_path):
    """Integer, Boolean and String connections exported and run by libcosim (which ignores
    Enumerations): b.echo as this master computes it, b's inputs observed before the exchange."""
    from master.cosim import ssp
    from tests.master.cosim.test_ssp import run_libcosim

    data = ramp_pair(stair_fmu, connections=SIGNALS[:3], algorithm={"name": "jacobi"})
    del data["parameters"]["a"]["mode"]
    data["parameters"]["a"]["label"] = "abc"
    system = bind_file(write_scenario, data)
    ours = simulation.run(system).frame
    theirs = run_libcosim(ssp.export(system, tmp_path / "signals.ssp"), ["b.echo"], len(ours) - 1)
    # libcosim observes b.echo after b's step, with the inputs of the step's start (k - 1 steps).
    np.testing.assert_array_equal(theirs[:, 0], ours["b.echo"].to_numpy()[:-1])
    assert ours["b.echo"].iloc[0] == 0 + 10 * 1 + 100 * 3 + 1000 * 1


def test_variables_shows_what_each_output_depends_on(stair_fmu, capsys, test_fmus):
    assert cli.main(["variables", str(stair_fmu), "--wide"]) == 0
    rows = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()[2:]}
    assert "all inputs (not declared)" in rows["y"] and "not declared" not in rows["rate"]
    assert cli.main(["variables", str(test_fmus["spring"]), "--wide"]) == 0
    rows = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()[2:]}
    assert "x_a, v_a, x_b, v_b" in rows["F_a"] and " none " in rows["port_stiffness"]


def test_enumeration_items_go_by_their_declared_values(write_scenario, stair_fmu, tmp_path):
    """Items are set and read as the values the FMU declares, not as their positions: with an item
    idle = 0 declared before up = 1 and down = 2, mode down is still the FMU's 2 (its position, 3,
    is no value the FMU takes) and the ramp falls; an SSP's Integer 2 for it is down, its 0 idle."""
    shifted = rewritten_description(
        stair_fmu, tmp_path / "shifted.fmu", '<Item name="up" value="1"/>',
        '<Item name="idle" value="0"/><Item name="up" value="1"/>')
    mode = interface.read(shifted).variables["mode"]
    assert mode.items == ["idle", "up", "down"] and mode.item_values == [0, 1, 2]
    assert (mode.item_value("down"), mode.item_name(0), mode.item_name(3)) == (2, "idle", None)
    result = simulation.run(bind_file(write_scenario, ramp_pair(shifted)))
    assert result.completed, result.message
    t = result.frame["time"].to_numpy()
    np.testing.assert_allclose(result.frame["b.y"], 1.5 - t, rtol=0, atol=1e-14)
