"""Scenario files: what to simulate, read from YAML, checked, and bound to the FMUs' variables.

A scenario names FMU instances, their parameter values, the connections between them (by default the
paper's Fig. 4), table inputs, the time span, the co-simulation algorithm and what to record. A file
may ``extends:`` another and override parts of it: mappings merge key by key, any other value
(lists included) replaces, and ``null`` deletes a key. The format is described in docs/master.md.

Every mistake in a scenario raises :class:`ScenarioError` with one line naming the file, the place in
it and what is wrong.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, NoReturn

import numpy as np
import pandas as pd
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from master.fmu import interface
from master.paper import topology
from master.fmu.interface import Interface, Variable
from master.errors import UsageError


class ScenarioError(UsageError):
    """A scenario that cannot be run as written; the message is one line."""


# ---- the schema ------------------------------------------------------------------------------

class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)


class Connection(_Strict):
    """``source -> target``, each ``fmu.variable``; written as that string or {from:, to:}."""

    source: str = Field(alias="from")
    target: str = Field(alias="to")

    @model_validator(mode="before")
    @classmethod
    def _from_arrow(cls, value: Any) -> Any:
        if isinstance(value, str):
            parts = [p.strip() for p in value.split("->")]
            if len(parts) != 2 or not all(parts):
                raise ValueError(f"expected 'fmu.output -> fmu.input', got {value!r}")
            return {"from": parts[0], "to": parts[1]}
        return value

    def __str__(self) -> str:
        return f"{self.source} -> {self.target}"


class PowerBondSpec(_Strict):
    """A force/velocity port of a coupling FMU (see :class:`master.paper.topology.PowerBond`)."""

    force: str
    velocity: str


class InitialCopySpec(_Strict):
    """A value copied in initialization mode (see :class:`master.paper.topology.InitialCopy`)."""

    source: str = Field(alias="from")
    target: str = Field(alias="to")
    enable: str | None = None


class Table(_Strict):
    """Input signals from a CSV or Parquet file with a ``time`` column and one column per element."""

    file: Path
    interpolation: Literal["linear", "hold"] = "linear"
    connect: dict[str, str]  # column base name -> fmu.input


class Adaptive(_Strict):
    """Communication step control from the power residual (energy-conservation based, ECCO-like)."""

    min_step: float = Field(gt=0)
    max_step: float = Field(gt=0)
    tolerance: float = Field(1e-4, gt=0)       # J, absolute energy residual per step
    rel_tolerance: float = Field(1e-3, ge=0)   # relative to the energy exchanged per step
    safety: float = Field(0.8, gt=0, le=1)
    p_gain: float = Field(0.2, ge=0)
    i_gain: float = Field(0.15, gt=0)
    min_factor: float = Field(0.5, gt=0, le=1)
    max_factor: float = Field(1.2, ge=1)

    @model_validator(mode="after")
    def _bounds(self) -> "Adaptive":
        if self.min_step > self.max_step:
            raise ValueError("min_step must not exceed max_step")
        return self


class JointSpec(_Strict):
    """monolithic: the two FMUs integrated as one system and the coupling outputs that give the
    spring's linearized law between their ports (defaults: the human and the exoskeleton of Fig. 4,
    master/topology.py)."""

    sides: tuple[str, str] = topology.JOINT
    stiffness: str = topology.JOINT_LAW[0]
    damping: str = topology.JOINT_LAW[1]


class Algorithm(_Strict):
    """The co-simulation algorithm and its options (options of other algorithms are ignored, so a
    variant can switch the algorithm without clearing them)."""

    name: Literal["gauss_seidel", "jacobi", "iterative", "monolithic"] = "gauss_seidel"
    order: list[str] | None = None                  # gauss_seidel: stepping order
    tolerance: float = Field(1e-8, gt=0)            # iterative: relative change of the inputs
    abs_tolerance: float = Field(1e-10, gt=0)       # iterative: absolute change of the inputs
    max_iterations: int = Field(20, ge=1)           # iterative: per communication step
    relaxation: float = Field(1.0, gt=0, le=1)      # iterative: under-relaxation of the inputs
    joint: JointSpec = JointSpec()                  # monolithic: what is integrated as one
    adaptive: Adaptive | None = None
    native: bool = True  # fixed-step gauss_seidel: run the loop in C (same numbers, less overhead)


class Record(_Strict):
    """What to record: ``fmu.variable`` or a whole ``fmu`` (its outputs); default every output."""

    variables: list[str] | None = None
    interval: float | None = Field(None, gt=0)  # s; default: every communication step


class Scenario(_Strict):
    """A scenario file after ``extends`` and overrides are applied."""

    description: str = ""
    fmus: dict[str, str]
    parameters: dict[str, dict[str, Any]] = {}
    connections: list[Connection] | None = None
    power_bonds: list[PowerBondSpec] | None = None
    initialization: list[InitialCopySpec] | None = None
    tables: dict[str, Table] = {}
    start: float = 0.0
    stop: float
    step: float = Field(gt=0)
    algorithm: Algorithm = Algorithm()
    record: Record = Record()
    output: str | None = None  # result file name (.csv or .parquet), relative to the output folder
    source: Path | None = Field(None, exclude=True)

    @field_validator("fmus")
    @classmethod
    def _some_fmus(cls, fmus: dict[str, str]) -> dict[str, str]:
        if not fmus:
            raise ValueError("a scenario needs at least one FMU")
        for name in fmus:
            if not name.isidentifier():
                raise ValueError(f"FMU instance name {name!r} must be an identifier")
        return fmus

    @model_validator(mode="after")
    def _time_span(self) -> "Scenario":
        if not self.stop > self.start:
            raise ValueError(f"stop ({self.stop}) must be after start ({self.start})")
        return self


# ---- reading files -----------------------------------------------------------------------------

class _Loader(yaml.SafeLoader):
    """YAML with YAML 1.2 numbers: ``1e9`` is a float (PyYAML's YAML 1.1 reads it as a string)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^[-+]?(?:[0-9][0-9_]*\.[0-9_]*(?:[eE][-+]?[0-9]+)?|\.[0-9_]+(?:[eE][-+]?[0-9]+)?
               |[0-9][0-9_]*[eE][-+]?[0-9]+|\.inf|\.Inf|\.INF|\.nan|\.NaN|\.NAN)$""", re.X),
    list("-+0123456789."))


def _yaml(text: str):
    return yaml.load(text, Loader=_Loader)


def load(path: Path | str, overrides: list[str] = ()) -> Scenario:
    """Read a scenario file, apply its ``extends`` chain and ``--set`` style overrides, check it."""
    path = Path(path)
    data = _read_chain(path.resolve(), [])
    for override in overrides:
        _apply_override(data, override, path)
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as error:
        raise ScenarioError(f"{path}: {_one_line(error)}") from None
    scenario.source = path
    return scenario


def _read_chain(path: Path, seen: list[Path]) -> dict:
    if path in seen:
        raise ScenarioError(f"{seen[-1]}: extends {path.name}: circular extends chain")
    if not path.is_file():
        where = f"{seen[-1]}: extends" if seen else "scenario file"
        raise ScenarioError(f"{where}: file not found: {path}")
    try:
        data = _yaml(path.read_text()) or {}
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = f" line {mark.line + 1}" if mark else ""
        raise ScenarioError(f"{path}:{line}: not valid YAML ({getattr(error, 'problem', error)})") \
            from None
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: a scenario is a mapping of keys (fmus, stop, step, ...)")
    _absolute_paths(data, path.parent)
    base = data.pop("extends", None)
    if base is None:
        return data
    merged = _read_chain((path.parent / base).resolve(), [*seen, path])
    return _merge(merged, data)


def _absolute_paths(data: dict, directory: Path) -> None:
    """Make the file paths of one scenario file relative to that file, before files are merged."""
    for name, spec in (data.get("fmus") or {}).items():
        if isinstance(spec, str) and _is_path(spec):
            data["fmus"][name] = str((directory / spec).resolve())
    for table in (data.get("tables") or {}).values():
        if isinstance(table, dict) and isinstance(table.get("file"), str):
            table["file"] = str((directory / table["file"]).resolve())


def _is_path(spec: str) -> bool:
    return spec.endswith(".fmu") or "/" in spec


def _merge(base: dict, override: dict) -> dict:
    merged = dict(base)
    for key, value in override.items():
        if value is None:
            merged.pop(key, None)
        elif isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def _apply_override(data: dict, override: str, path: Path) -> None:
    """``fmu.variable=value`` sets a parameter; ``key.sub=value`` any other scenario key."""
    key, sep, text = override.partition("=")
    keys = key.strip().split(".")
    if not sep or not all(keys):
        raise ScenarioError(f"--set {override}: expected NAME=VALUE, e.g. coupling.k_t=[1e3,1e3,1e3]")
    try:
        value = _yaml(text)
    except yaml.YAMLError:
        raise ScenarioError(f"--set {override}: value is not valid YAML") from None
    if keys[0] in (data.get("fmus") or {}):
        if len(keys) != 2:
            raise ScenarioError(f"--set {override}: expected FMU.VARIABLE=VALUE")
        data.setdefault("parameters", {}).setdefault(keys[0], {})[keys[1]] = value
    elif keys[0] in Scenario.model_fields:
        target = data
        for k in keys[:-1]:
            target = target.setdefault(k, {})
            if not isinstance(target, dict):
                raise ScenarioError(f"--set {override}: {k} is not a mapping")
        target[keys[-1]] = value
    else:
        fmus = ", ".join(data.get("fmus") or {})
        raise ScenarioError(f"--set {override}: {keys[0]!r} is neither an FMU of {path.name} "
                            f"({fmus}) nor a scenario key")


def _one_line(error: ValidationError) -> str:
    first = error.errors()[0]
    where = ".".join(str(p) for p in first["loc"])
    message = first["msg"].removeprefix("Value error, ")
    if first["type"] == "extra_forbidden":
        message = "unknown key"
    return f"{where}: {message}" if where else message


# ---- binding a scenario to its FMUs ----------------------------------------------------------

@dataclass
class Port:
    """A whole variable of one FMU instance."""

    fmu: str
    variable: Variable

    def __str__(self) -> str:
        return f"{self.fmu}.{self.variable.name}"


@dataclass
class Wire:
    """A connection of an output to an input of the same size."""

    source: Port
    target: Port


@dataclass
class Setting:
    """Values given to a parameter (or a constant input) before initialization, flattened."""

    port: Port
    values: list


@dataclass
class TableInput:
    """One input fed from a table column group, interpolated at each communication point."""

    name: str
    target: Port
    times: np.ndarray
    values: np.ndarray      # (len(times), target size)
    interpolation: str


@dataclass
class Bond:
    """A power bond with the two connections that carry its force and its velocity."""

    force: Wire             # coupling output -> receiving side's input
    velocity: Wire          # receiving side's output -> coupling input

    @property
    def label(self) -> str:
        return str(self.force.source)


@dataclass
class Joint:
    """monolithic: the two sides integrated as one system and the coupling law between them."""

    sides: tuple[str, str]
    stiffness: Port
    damping: Port


@dataclass
class Copy:
    """A value copied in initialization mode, and the Boolean parameter that enables it."""

    source: Port
    target: Port
    enable: Port | None


@dataclass
class System:
    """A scenario bound to its FMUs: everything the simulation needs, checked."""

    scenario: Scenario
    interfaces: dict[str, Interface]
    settings: list[Setting]
    wires: list[Wire]
    tables: list[TableInput]
    bonds: list[Bond]
    copies: list[Copy]
    order: list[str]              # Gauss-Seidel stepping order
    exchange_order: list[str]     # feedthrough FMUs after the feedthrough FMUs feeding them
    feedthrough: set[str]         # FMUs with a connected output depending directly on inputs
    record: list[Port]
    joint: Joint | None = None    # monolithic: the jointly integrated pair


def bind(scenario: Scenario, known: dict[Path, Interface] | None = None) -> System:
    """Load the FMU interfaces of a scenario (building FMUs on demand) and check it against them.

    ======  ======================================================================================
    known   interfaces already read, by FMU file: used instead of reading the file again, and
            added to (for many runs of unchanging FMU files, as a sweep's worker makes)
    ======  ======================================================================================
    """
    where = scenario.source or Path("scenario")
    interfaces = {n: _interface(n, s, where, known) for n, s in scenario.fmus.items()}
    return _Binder(scenario, where, interfaces).system()


def fmu_file(spec: str) -> Path:
    """The FMU file of an ``fmus:`` entry: a .fmu path, a source folder, or a name in fmu_sources/.

    Source folders are built on demand; a ScenarioError says what is wrong with ``spec``.
    """
    from master.fmu import build, declaration  # the build needs a compiler: import it only when used

    try:
        if spec.endswith(".fmu"):
            return Path(spec)
        source = Path(spec)
        if _is_path(spec):
            if not (source / "model.yaml").is_file():
                raise ScenarioError(f"{spec} is neither an .fmu file nor an FMU source folder "
                                    "(with model.yaml)")
            out_dir = build.REPO / "build" / "fmus"
            return build.ensure_built([source.name], root=source.parent, out_dir=out_dir)[source.name]
        available = build.source_dirs()
        if spec not in available:
            close = difflib.get_close_matches(spec, available, n=3)
            hint = f"closest: {', '.join(close)}" if close else f"available: {', '.join(available)}"
            raise ScenarioError(f"no FMU named {spec!r} in fmu_sources/ ({hint})")
        return build.ensure_built([spec])[spec]
    except (build.BuildError, declaration.DeclarationError) as error:
        first = str(error).splitlines()[0]
        raise ScenarioError(f"building {spec} failed: {first}") from None


def _interface(name: str, spec: str, where: Path, known: dict[Path, Interface] | None) -> Interface:
    try:
        path = fmu_file(spec)
        if known is None:
            return interface.read(path)
        if path not in known:
            known[path] = interface.read(path)
        return known[path]
    except (ScenarioError, interface.InterfaceError) as error:
        raise ScenarioError(f"{where}: fmus.{name}: {error}") from None


class _Binder:
    """Checks one scenario against its FMU interfaces, building the :class:`System` step by step."""

    def __init__(self, scenario: Scenario, where: Path, interfaces: dict[str, Interface]):
        self.scenario = scenario
        self.where = where
        self.interfaces = interfaces

    def fail(self, place: str, message: str) -> NoReturn:
        raise ScenarioError(f"{self.where}: {place}: {message}")

    def check_algorithm(self, wires: list) -> None:
        """The implicit coupling ports add the coupling's change within a step themselves; iterating
        the step to its end-of-step wrench would count that stiffness twice."""
        if self.scenario.algorithm.name != "iterative":
            return
        ports = [w for w in wires if w.source.variable.name in ("port_stiffness", "port_damping")]
        if ports:
            self.fail("algorithm", f"'iterative' cannot be combined with the implicit coupling "
                      f"ports ({ports[0].source.fmu}.{ports[0].source.variable.name} -> "
                      f"{ports[0].target.fmu}.{ports[0].target.variable.name}); use gauss_seidel "
                      "or jacobi, or give the scenario connections without them")

    def joint(self, record: list[Port]) -> Joint | None:
        """monolithic: the pair and the law, checked (fixed steps in the native loop, no String
        recorded)."""
        a = self.scenario.algorithm
        if a.name != "monolithic":
            return None
        if not a.native:
            self.fail("algorithm.native", "the monolithic algorithm runs in the native loop only")
        if a.adaptive is not None:
            self.fail("algorithm.adaptive", "the monolithic algorithm takes fixed steps")
        sides = a.joint.sides
        for fmu in sides:
            if fmu not in self.interfaces:
                self.fail("algorithm.joint.sides", f"no FMU {fmu!r} in this scenario")
        if sides[0] == sides[1]:
            self.fail("algorithm.joint.sides", f"two different FMUs are needed, got {sides[0]!r} "
                      "twice")
        law = [self.port(text, f"algorithm.joint.{what}", ("output",), "the law is an output")
               for what, text in (("stiffness", a.joint.stiffness), ("damping", a.joint.damping))]
        for port in law:
            if port.variable.size != 6 or port.variable.type != "Real":
                self.fail("algorithm.joint", f"{port} must be 6 Real values (per world axis: "
                          f"translation, rotation), it is {port.variable.shape_text()}")
        bad = [p for p in record if p.variable.type == "String"]
        if bad:
            self.fail("record", f"{bad[0]} is a String: a monolithic run records numbers only")
        return Joint(tuple(sides), law[0], law[1])

    def system(self) -> System:
        from master.cosim.algorithms import exchange_order

        wires = self.wires()
        self.check_algorithm(wires)
        tables = self.tables()
        settings = self.settings(wires, tables)
        self.check_inputs_fed(wires, tables, settings)
        edges = {(w.source.fmu, w.target.fmu) for w in wires}
        # An FMU counts as feedthrough where one of its connected outputs depends on its inputs.
        feedthrough = {w.source.fmu for w in wires if w.source.variable.feedthrough}
        try:
            exchange = exchange_order(list(self.interfaces), edges, feedthrough)
        except ValueError as error:
            self.fail("connections", str(error))
        record = self.record()
        return System(scenario=self.scenario, interfaces=self.interfaces, settings=settings,
                      wires=wires, tables=tables, bonds=self.bonds(wires), copies=self.copies(),
                      order=self.order(edges, feedthrough), exchange_order=exchange,
                      feedthrough=feedthrough, record=record, joint=self.joint(record))

    # -- names --

    def port(self, text: str, place: str, causalities: tuple[str, ...] | None = None,
             role: str = "") -> Port:
        fmu, dot, name = text.partition(".")
        if fmu not in self.interfaces:
            close = difflib.get_close_matches(fmu, self.interfaces, n=3)
            hint = f" (closest: {', '.join(close)})" if close else ""
            self.fail(place, f"{text}: no FMU {fmu!r} in this scenario{hint}")
        if not dot or not name:
            self.fail(place, f"{text}: expected fmu.variable")
        return Port(fmu, self.variable(fmu, name, place, causalities, role))

    def variable(self, fmu: str, name: str, place: str, causalities: tuple[str, ...] | None = None,
                 role: str = "") -> Variable:
        variables = self.interfaces[fmu].variables
        if name not in variables:
            close = difflib.get_close_matches(name, variables, n=3, cutoff=0.5)
            hint = f" (closest: {', '.join(close)})" if close else ""
            self.fail(place, f"{fmu}.{name}: unknown variable of {fmu}{hint}")
        variable = variables[name]
        if causalities and variable.causality not in causalities:
            self.fail(place, f"{fmu}.{name} is {_article(variable.causality)} {variable.causality}, "
                             f"{role or 'expected ' + ' or '.join(causalities)}")
        return variable

    # -- connections --

    def wires(self) -> list[Wire]:
        given = self.scenario.connections
        links = [(str(c), c.source, c.target) for c in given] if given is not None else \
            [(f"{l.source} -> {l.target}", l.source, l.target)
             for l in topology.present(topology.CONNECTIONS, set(self.interfaces))]
        label = "connections" if given is not None else "connections (Fig. 4 default)"
        wires, fed = [], {}
        for i, (text, source, target) in enumerate(links):
            place = f"{label}[{i}] {text}"
            wire = Wire(self.port(source, place, ("output",), "not an output: a connection starts at "
                                                             "an output"),
                        self.port(target, place, ("input",), "not an input: a connection ends at an "
                                                            "input"))
            self.check_wire(wire, place)
            if str(wire.target) in fed:
                self.fail(place, f"{wire.target} is already fed by {fed[str(wire.target)]}")
            fed[str(wire.target)] = str(wire.source)
            wires.append(wire)
        return wires

    def check_wire(self, wire: Wire, place: str) -> None:
        s, t = wire.source.variable, wire.target.variable
        if s.type != "Real" or t.type != "Real":
            self.fail(place, f"only Real variables are connected ({wire.source} is {s.type}, "
                             f"{wire.target} is {t.type})")
        if s.shape != t.shape:
            self.fail(place, f"shapes differ: {wire.source} is {s.shape_text()}, "
                             f"{wire.target} is {t.shape_text()}")

    # -- tables --

    def tables(self) -> list[TableInput]:
        inputs = []
        for name, table in self.scenario.tables.items():
            frame = self.read_table(name, table)
            times = frame["time"].to_numpy(dtype=float)
            for column, target in table.connect.items():
                place = f"tables.{name}.connect.{column}"
                port = self.port(target, place, ("input",), "not an input: a table feeds an input")
                if port.variable.type != "Real":
                    self.fail(place, f"{port} is {port.variable.type}; tables feed Real inputs")
                names = [column] if not port.variable.shape else \
                    [column + n[len(port.variable.name):] for n in port.variable.element_names()]
                missing = [n for n in names if n not in frame.columns]
                if missing:
                    self.fail(place, f"{table.file.name} has no column {missing[0]!r} "
                                     f"({port} needs {len(names)}: {names[0]} ...)")
                values = frame[names].to_numpy(dtype=float)
                if not np.isfinite(values).all():
                    self.fail(place, f"{table.file.name}: columns {column} hold non-finite values")
                inputs.append(TableInput(name, port, times, values, table.interpolation))
        return inputs

    def read_table(self, name: str, table: Table) -> pd.DataFrame:
        place = f"tables.{name}.file"
        path = table.file
        if not path.is_file():
            self.fail(place, f"file not found: {path}")
        try:
            frame = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
        except ImportError as error:
            self.fail(place, f"cannot read Parquet: {error}")
        except Exception as error:  # pandas raises many kinds for malformed files
            self.fail(place, f"{path.name} cannot be read ({type(error).__name__}: {error})")
        if "time" not in frame.columns:
            self.fail(place, f"{path.name} has no 'time' column")
        times = frame["time"].to_numpy(dtype=float)
        if len(times) < 2 or not np.all(np.diff(times) > 0):
            self.fail(place, f"{path.name}: 'time' must increase strictly (at least two rows)")
        return frame

    # -- parameters --

    def settings(self, wires: list[Wire], tables: list[TableInput]) -> list[Setting]:
        fed = {str(w.target): str(w.source) for w in wires} | \
              {str(t.target): f"table {t.name}" for t in tables}
        settings = []
        for fmu, values in self.scenario.parameters.items():
            if fmu not in self.interfaces:
                close = difflib.get_close_matches(fmu, self.interfaces, n=3)
                hint = f" (closest: {', '.join(close)})" if close else ""
                self.fail(f"parameters.{fmu}", f"no FMU {fmu!r} in this scenario{hint}")
            for name, value in (values or {}).items():
                place = f"parameters.{fmu}.{name}"
                variable = self.variable(fmu, name, place, ("parameter", "input"),
                                         "which cannot be set: only parameters and inputs take values")
                if variable.variability == "constant":
                    self.fail(place, f"{fmu}.{name} is a constant")
                if f"{fmu}.{name}" in fed:
                    self.fail(place, f"{fmu}.{name} is an input fed by {fed[f'{fmu}.{name}']}; "
                                     "it cannot also be given a value")
                settings.append(Setting(Port(fmu, variable), convert(variable, value, place,
                                                                     self.where)))
        return settings

    def check_inputs_fed(self, wires: list[Wire], tables: list[TableInput],
                         settings: list[Setting]) -> None:
        fed = {str(w.target) for w in wires} | {str(t.target) for t in tables} | \
              {str(s.port) for s in settings}
        for fmu, iface in self.interfaces.items():
            for variable in iface.by_causality("input"):
                if f"{fmu}.{variable.name}" not in fed and variable.start is None:
                    self.fail("connections", f"input {fmu}.{variable.name} is not connected and has "
                                             "no start value: connect it or give it a value")

    # -- power bonds and initialization --

    def bonds(self, wires: list[Wire]) -> list[Bond]:
        given = self.scenario.power_bonds
        specs = [(b.force, b.velocity) for b in given] if given is not None else \
            [(b.force, b.velocity) for b in topology.present(topology.POWER_BONDS, set(self.interfaces))]
        by_source = {}
        for w in wires:
            by_source.setdefault(str(w.source), []).append(w)
        bonds = []
        for i, (force, velocity) in enumerate(specs):
            place = f"power_bonds[{i}]"
            f_port = self.port(force, place, ("output",), "a power bond's force is an output")
            v_port = self.port(velocity, place, ("output",), "a power bond's velocity is an output")
            f_wire = next((w for w in by_source.get(force, []) if w.target.fmu == v_port.fmu), None)
            v_wire = next((w for w in by_source.get(velocity, []) if w.target.fmu == f_port.fmu), None)
            if f_wire is None or v_wire is None:
                if given is None:
                    continue  # a default bond whose connections the scenario replaced
                missing = f"{force} -> {v_port.fmu}" if f_wire is None else f"{velocity} -> {f_port.fmu}"
                self.fail(place, f"no connection {missing}.* carries this bond")
            if f_port.variable.size != v_port.variable.size:
                self.fail(place, f"{force} has {f_port.variable.size} elements, {velocity} "
                                 f"{v_port.variable.size}: force and velocity must pair up")
            bonds.append(Bond(f_wire, v_wire))
        return bonds

    def copies(self) -> list[Copy]:
        given = self.scenario.initialization
        specs = [(c.source, c.target, c.enable) for c in given] if given is not None else \
            [(c.source, c.target, c.enable)
             for c in topology.present(topology.INITIAL_COPIES, set(self.interfaces))]
        copies = []
        for i, (source, target, enable) in enumerate(specs):
            place = f"initialization[{i}]"
            s = self.port(source, place, ("output",), "an initial value is copied from an output")
            t = self.port(target, place, ("parameter", "input"), "an initial value goes to a "
                                                                 "parameter or input")
            if s.variable.shape != t.variable.shape or s.variable.type != t.variable.type:
                self.fail(place, f"{s} ({s.variable.type} {s.variable.shape_text()}) does not fit "
                                 f"{t} ({t.variable.type} {t.variable.shape_text()})")
            e = None
            if enable is not None:
                e = self.port(enable, place, ("parameter",), "the enabling switch is a parameter")
                if e.variable.type != "Boolean":
                    self.fail(place, f"{e} is {e.variable.type}, not a Boolean switch")
            copies.append(Copy(s, t, e))
        return copies

    # -- order and recording --

    def order(self, edges: set[tuple[str, str]], feedthrough: set[str]) -> list[str]:
        from master.cosim.algorithms import derive_order

        given = self.scenario.algorithm.order
        if given is None:
            rank = {name: i for i, name in enumerate(topology.ORDER)}
            names = sorted(self.interfaces, key=lambda n: (rank.get(n, len(rank)),
                                                          list(self.interfaces).index(n)))
            return derive_order(names, edges, feedthrough)
        unknown = [n for n in given if n not in self.interfaces]
        if unknown:
            self.fail("algorithm.order", f"no FMU {unknown[0]!r} in this scenario")
        if sorted(given) != sorted(self.interfaces):
            missing = sorted(set(self.interfaces) - set(given)) or \
                sorted(n for n in set(given) if given.count(n) > 1)
            self.fail("algorithm.order", f"must name every FMU exactly once ({missing[0]})")
        return list(given)

    def record(self) -> list[Port]:
        entries = self.scenario.record.variables
        if entries is None:
            entries = list(self.interfaces)
        ports = []
        for i, entry in enumerate(entries):
            place = f"record.variables[{i}]"
            if entry in self.interfaces:
                ports += [Port(entry, v) for v in self.interfaces[entry].by_causality("output")
                          if v.type != "String"]
                continue
            port = self.port(entry, place)
            if port.variable.type == "String":
                self.fail(place, f"{entry} is a String; only numbers are recorded")
            ports.append(port)
        unique = {str(p): p for p in ports}
        return list(unique.values())


def _article(word: str) -> str:
    return "an" if word[0] in "aeiou" else "a"


# ---- values ----------------------------------------------------------------------------------

def convert(variable: Variable, value: Any, place: str, where: Path | str) -> list:
    """The flattened FMI values of a YAML value for a variable, or a one-line ScenarioError."""
    name = variable.name

    def fail(message: str) -> NoReturn:
        raise ScenarioError(f"{where}: {place}: {message}")

    shape = variable.shape
    if not shape:
        if isinstance(value, (list, dict)):
            fail(f"{name} is a single {variable.type}, got a list")
        return [_scalar(variable, value, fail)]
    if not isinstance(value, list):
        kind = "vector" if len(shape) == 1 else "matrix"
        fail(f"{name} is a {kind} of {variable.shape_text()}; a single value "
             f"({value!r}) is not enough: give {_expected(shape)}")
    if len(shape) == 1:
        if len(value) != shape[0] or any(isinstance(v, list) for v in value):
            fail(f"{name} needs {_expected(shape)}, got {_described(value)}")
        return [_scalar(variable, v, fail) for v in value]
    rows, cols = shape
    if len(value) != rows or not all(isinstance(r, list) and len(r) == cols for r in value):
        fail(f"{name} needs {_expected(shape)}, got {_described(value)}")
    return [_scalar(variable, v, fail) for row in value for v in row]


def _expected(shape: tuple[int, ...]) -> str:
    if len(shape) == 1:
        return f"a list of {shape[0]} values"
    return f"a list of {shape[0]} rows of {shape[1]} values"


def _described(value: list) -> str:
    if value and all(isinstance(r, list) for r in value):
        lengths = sorted({len(r) for r in value})
        return f"{len(value)} rows of {'/'.join(map(str, lengths))}"
    return f"{len(value)} values"


def _scalar(variable: Variable, value: Any, fail) -> Any:
    kind = variable.type
    if kind == "Real":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            fail(f"{variable.name} takes numbers ({variable.unit or 'no unit'}), got {value!r}")
        if not math.isfinite(value):
            fail(f"{variable.name}: {value!r} is not a finite number")
        return float(value)
    if kind == "Integer":
        if isinstance(value, bool) or not isinstance(value, int):
            fail(f"{variable.name} takes integers, got {value!r}")
        return value
    if kind == "Boolean":
        if not isinstance(value, bool):
            fail(f"{variable.name} takes true or false, got {value!r}")
        return value
    if kind == "Enumeration":
        if value not in variable.items:
            fail(f"{variable.name} is one of {', '.join(variable.items)}; got {value!r}")
        return variable.items.index(value) + 1
    if not isinstance(value, str):
        fail(f"{variable.name} takes a string, got {value!r}")
    return value
