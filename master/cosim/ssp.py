"""Export a scenario as an SSP 1.0 file (System Structure and Parameterization), for other masters.

The archive holds ``SystemStructure.ssd`` and the FMUs under ``resources/``. Each FMU instance is a
component with its parameter values as an inline parameter set; every connection becomes one SSP
connection per scalar element. The default experiment carries the start and stop time and, as an
Open Simulation Platform annotation, a fixed-step algorithm with the scenario's step, so libcosim
runs the system as this master's ``jacobi`` algorithm does.

Initial copies (a value one FMU takes from another's output at the start) have no SSP equivalent:
the exporter evaluates them once, as the master's initialization does, and writes the copied values
as parameter values. Table inputs, power bonds and recording settings are master features and are
not part of an SSP; a scenario with table inputs is refused.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from master.cosim.binding import Port, Setting, System
from master.errors import UsageError

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
SSV_TYPE = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean",
            "String": "String"}


class SspError(UsageError):
    """A scenario that cannot be expressed as an SSP file."""


def export(system: System, path: Path | str) -> Path:
    """Write the scenario of ``system`` as an .ssp archive; returns its path."""
    path = Path(path)
    if path.suffix != ".ssp":
        raise SspError(f"{path.name}: an SSP file ends in .ssp")
    if system.tables:
        names = ", ".join(sorted({t.name for t in system.tables}))
        raise SspError(f"table inputs ({names}) cannot be exported: SSP has no signal sources")
    sources = {name: f"resources/{iface.path.name}" for name, iface in system.interfaces.items()}
    copies = _initial_copies(system)
    replaced = {str(c.port) for c in copies}
    settings = [st for st in system.settings if str(st.port) not in replaced] + copies
    document = system_structure(system, sources, settings)
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("SystemStructure.ssd", document)
        for name in dict.fromkeys(sources.values()):
            iface = next(i for n, i in system.interfaces.items() if sources[n] == name)
            archive.write(iface.path, name)
    return path


def system_structure(system: System, sources: dict[str, str], settings: list[Setting]) -> str:
    """The SystemStructure.ssd document."""
    for prefix, uri in NS.items():
        ET.register_namespace(prefix, uri)
    s = system.scenario
    root = ET.Element(_q("ssd:SystemStructureDescription"),
                      {"name": s.source.stem if s.source else "scenario", "version": "1.0"})
    ssd_system = ET.SubElement(root, _q("ssd:System"), name="system",
                               description=s.description or "exported by exocosim")
    elements = ET.SubElement(ssd_system, _q("ssd:Elements"))
    connectors = _connectors(system)
    for name in system.interfaces:
        component = ET.SubElement(elements, _q("ssd:Component"), name=name, source=sources[name],
                                  type="application/x-fmu-sharedlibrary")
        if connectors[name]:
            block = ET.SubElement(component, _q("ssd:Connectors"))
            for connector, kind in connectors[name].items():
                c = ET.SubElement(block, _q("ssd:Connector"), name=connector, kind=kind)
                ET.SubElement(c, _q("ssc:Real"))
        own = [st for st in settings if st.port.fmu == name]
        if own:
            _parameter_binding(component, own)
    connections = ET.SubElement(ssd_system, _q("ssd:Connections"))
    for wire in system.wires:
        for out, into in zip(wire.source.variable.element_names(), wire.target.variable.element_names()):
            ET.SubElement(connections, _q("ssd:Connection"), startElement=wire.source.fmu,
                          startConnector=out, endElement=wire.target.fmu, endConnector=into)
    experiment = ET.SubElement(root, _q("ssd:DefaultExperiment"), startTime=repr(s.start),
                               stopTime=repr(s.stop))
    annotation = ET.SubElement(ET.SubElement(experiment, _q("ssd:Annotations")),
                               _q("ssc:Annotation"), type="com.opensimulationplatform")
    ET.SubElement(ET.SubElement(annotation, _q("osp:Algorithm")), _q("osp:FixedStepAlgorithm"),
                  baseStepSize=repr(s.step))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def _connectors(system: System) -> dict[str, dict[str, str]]:
    connectors: dict[str, dict[str, str]] = {name: {} for name in system.interfaces}
    for wire in system.wires:
        for end, kind in ((wire.source, "output"), (wire.target, "input")):
            for element in end.variable.element_names():
                connectors[end.fmu][element] = kind
    return connectors


def _parameter_binding(component: ET.Element, settings: list[Setting]) -> None:
    values = ET.SubElement(ET.SubElement(ET.SubElement(component, _q("ssd:ParameterBindings")),
                                         _q("ssd:ParameterBinding")), _q("ssd:ParameterValues"))
    parameters = ET.SubElement(ET.SubElement(values, _q("ssv:ParameterSet"), version="1.0",
                                             name="scenario"), _q("ssv:Parameters"))
    for setting in settings:
        variable = setting.port.variable
        for element, value in zip(variable.element_names(), setting.values):
            p = ET.SubElement(parameters, _q("ssv:Parameter"), name=element)
            ET.SubElement(p, _q(f"ssv:{SSV_TYPE[variable.type]}"), value=_text(value))


def _text(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _initial_copies(system: System) -> list[Setting]:
    """The values the master's initialization would copy, as settings (enable switches included)."""
    if not system.copies:
        return []
    from master.cosim.simulation import initial_copy_values

    settings = []
    for copy, values in zip(system.copies, initial_copy_values(system)):
        settings.append(Setting(copy.target, values))
        if copy.enable is not None:
            settings.append(Setting(Port(copy.enable.fmu, copy.enable.variable), [True]))
    return settings


def _q(name: str) -> str:
    prefix, local = name.split(":")
    return f"{{{NS[prefix]}}}{local}"

