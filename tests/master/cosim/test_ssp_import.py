"""SSP import: an exported system runs here again as it ran before export; .ssd files beside their
FMUs with .ssv parameter files; every file this master cannot read or run is a one-line error."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest

import master
from master import cli
from master.cosim import scenario, simulation, ssp
from master.cosim.ssp_import import SspImportError
from tests.master.conftest import two_mass


def pushed_pair(tmp_path) -> dict:
    """The two-mass system under jacobi with a table pushing b (a table FMU once exported)."""
    data = two_mass(stop=0.2, algorithm={"name": "jacobi"})
    data["tables"] = {"push": {"file": "push.csv", "connect": {"wrench_ext": "b.wrench_ext"}}}
    (tmp_path / "push.csv").write_text("time," + ",".join(f"wrench_ext[{i}]" for i in range(1, 7))
                                       + "\n0,0,0,0,0,0,0\n0.05,1,0,-2,0,0,0\n0.2,0,0,0,0,0,0\n")
    return data


def test_an_exported_system_runs_as_before(write_scenario, tmp_path):
    """Export, import, run: every recorded value of every step equals the original jacobi run."""
    original = master.bind(scenario.load(write_scenario(pushed_pair(tmp_path))))
    path = ssp.export(original, tmp_path / "pair.ssp")
    before = simulation.run(original).frame
    imported = master.bind(scenario.load(path, ["record.variables=[a, b, spring]"]))
    assert set(imported.interfaces) == {"a", "b", "spring", "table_push"}
    after = simulation.run(imported).frame
    columns = [c for c in before.columns if not c.startswith("master.")]
    assert len(before) == len(after) == 201
    np.testing.assert_array_equal(after[columns].to_numpy(), before[columns].to_numpy())
    assert np.abs(before["b.x[1]"]).max() > 0


def test_a_scenario_extends_an_ssp_with_the_run_settings(write_scenario, tmp_path):
    system = master.bind(scenario.load(write_scenario(pushed_pair(tmp_path))))
    ssp.export(system, tmp_path / "pair.ssp")
    run = {"ssp": "pair.ssp", "stop": 0.05, "algorithm": {"name": "gauss_seidel"},
           "record": {"variables": ["a.x"]}, "parameters": {"spring": {"k": 50.0}}}
    loaded = scenario.load(write_scenario(run, "run.yaml"))
    assert loaded.stop == 0.05 and loaded.step == 1e-3 and loaded.algorithm.name == "gauss_seidel"
    assert loaded.parameters["spring"] == {"k": 50.0, "d": 1.0}
    result = simulation.run(master.bind(loaded))
    assert result.completed and list(result.frame.columns)[-3:] == ["a.x[1]", "a.x[2]", "a.x[3]"]


SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" name="ramp" version="1.0">
  <ssd:System name="ramp">
    <ssd:Elements>
      <ssd:Component name="a" source="stair.fmu">
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="a.ssv"/>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="stair.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="b"><ssv:Parameters>
            <ssv:Parameter name="label"><ssv:String value="rising ramp"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="0.05"/>
</ssd:SystemStructureDescription>
"""
SSV = """<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    version="1.0" name="a"><ssv:Parameters>
  <ssv:Parameter name="mode"><ssv:Enumeration value="down"/></ssv:Parameter>
  <ssv:Parameter name="rate"><ssv:Real value="2"/></ssv:Parameter>
  <ssv:Parameter name="x0"><ssv:Real value="1"/></ssv:Parameter>
  <ssv:Parameter name="jump"><ssv:Real value="0.5"/></ssv:Parameter>
</ssv:Parameters></ssv:ParameterSet>
"""


def test_an_ssd_beside_its_fmus_with_an_ssv_file(tmp_path, stair_fmu):
    """The ramps of the third-party tests, from an SSD: b.y = a.y + b.x = 1.5 - t."""
    (tmp_path / "stair.fmu").write_bytes(stair_fmu.read_bytes())
    (tmp_path / "ramp.ssd").write_text(SSD)
    (tmp_path / "a.ssv").write_text(SSV)
    loaded = scenario.load(tmp_path / "ramp.ssd", ["step=0.01"])
    assert loaded.parameters["a"] == {"mode": "down", "rate": 2.0, "x0": 1.0, "jump": 0.5}
    frame = simulation.run(master.bind(loaded)).frame
    t = frame["time"].to_numpy()
    np.testing.assert_allclose(frame["b.y"], 1.5 - t, rtol=0, atol=1e-14)
    assert (frame["b.label_length"] == len("rising ramp")).all()


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.replace('stopTime="0.05"', 'stopTime="soon"'), "stopTime 'soon' is not a number"),
    (lambda d: d.replace('source="stair.fmu"', 'source="car.fmu"', 1),
     "component a: its FMU 'car.fmu' is not found beside the file"),
    (lambda d: d.replace('endConnector="u"/>', 'endConnector="u"><ssc:LinearTransformation '
                                               'factor="2"/></ssd:Connection>'),
     "connection a.y -> b.u: transformations on connections are not supported"),
    (lambda d: d.replace('endConnector="u"', 'endConnector="w"'),
     "connection a.y -> b.w: b has no variable 'w'"),
    (lambda d: d.replace("<ssd:Elements>", '<ssd:Elements><ssd:System name="inner"/>'),
     "element inner: nested systems are not supported"),
    (lambda d: d.replace("<ssd:System ", "<ssd:Nothing ").replace("</ssd:System>", "</ssd:Nothing>"),
     "the description holds no ssd:System"),
    (lambda d: d[:200], "SystemStructure.ssd is not valid XML|ramp.ssd is not valid XML"),
])
def test_what_cannot_be_imported_is_one_line_with_exit_2(tmp_path, stair_fmu, capsys, edit, message):
    (tmp_path / "stair.fmu").write_bytes(stair_fmu.read_bytes())
    (tmp_path / "a.ssv").write_text(SSV)
    (tmp_path / "ramp.ssd").write_text(edit(SSD))
    assert cli.main(["run", str(tmp_path / "ramp.ssd"), "--set", "step=0.01", "--out",
                     str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert any(m in err for m in message.split("|")), err


@pytest.mark.parametrize("content, message", [
    (b"\x89PNG\r\n\x1a\n\x00\xff", "not a readable SSP archive"),
    (None, "the archive holds no SystemStructure.ssd"),
])
def test_an_unreadable_ssp_archive_is_one_line_with_exit_2(tmp_path, capsys, content, message):
    path = tmp_path / "system.ssp"
    if content is None:
        with zipfile.ZipFile(path, "w") as archive:
            archive.writestr("readme.txt", "nothing")
    else:
        path.write_bytes(content)
    with pytest.raises(SspImportError, match=message):
        scenario.load(path)
    assert cli.main(["run", str(path), "--quiet"]) == 2
    assert message in capsys.readouterr().err


def test_a_scenario_extends_a_file_or_an_ssp_not_both(write_scenario):
    path = write_scenario({"ssp": "x.ssp", "extends": "y.yaml"}, "both.yaml")
    with pytest.raises(scenario.ScenarioError, match="not both"):
        scenario.load(path)
