"""The golden output of every FMU: a short standalone run, stored in ``fmu_sources/NAME/golden.csv``
and compared by tests/fmus/test_every_fmu.py (as modelica/Reference-FMUs validate and simulate every
FMU with one test).

Each run is FMPy's ``simulate_fmu`` with the FMU's default experiment, cut to ``STEPS`` steps of its
default step size, of which every ``EVERY``-th row is kept (printed to 13 digits, for a comparison at
1e-10); the coupling, whose inputs would otherwise all be zero, gets a moving hand (``INPUTS``). A change that is meant to change an FMU's numbers regenerates the files, and says so::

    python -m tests.fmus.golden             # every FMU
    python -m tests.fmus.golden human       # one
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

from master.fmu import build, interface

STEPS = 200
EVERY = 4
DIGITS = 13

# The outputs kept, by variable (all Real outputs where an FMU is not listed): the human's muscle
# lengths, forces and Jacobian are left out to keep the file small.
OUTPUTS = {"human": ["q_H", "qd_H", "hand_pose", "hand_twist", "tau_M", "u", "energy",
                     "limit_work"]}


def _coupling_input(times: np.ndarray) -> np.ndarray:
    """A hand that moves and turns about x against a handle held at the origin."""
    w = 2 * np.pi
    angle, rate = 0.05 * np.sin(w * times), 0.05 * w * np.cos(w * times)
    names = [f"{body}_{kind}[{i}]" for body in ("hand", "handle")
             for kind, n in (("pose", 7), ("twist", 6)) for i in range(1, n + 1)]
    table = np.zeros(times.size, dtype=[("time", float)] + [(n, float) for n in names])
    table["time"] = times
    table["handle_pose[4]"] = 1
    table["hand_pose[1]"] = 0.01 * np.sin(w * times)
    table["hand_pose[3]"] = 0.002 * times
    table["hand_pose[4]"] = np.cos(angle / 2)
    table["hand_pose[5]"] = np.sin(angle / 2)
    table["hand_twist[1]"] = 0.01 * w * np.cos(w * times)
    table["hand_twist[3]"] = 0.002
    table["hand_twist[4]"] = rate
    return table


INPUTS = {"coupling": _coupling_input}


def path(name: str) -> Path:
    return build.SOURCES / name / "golden.csv"


def simulate(fmu: Path) -> tuple[list[str], np.ndarray]:
    """The golden run of one FMU now: column names (time first) and rows."""
    iface = interface.read(fmu)
    name = iface.model_name
    experiment = iface.model_description.defaultExperiment
    step = float(experiment.stepSize)
    stop = min(float(experiment.stopTime), STEPS * step)
    wanted = OUTPUTS.get(name) or [v.name for v in iface.by_causality("output") if v.type == "Real"]
    columns = [element for v in wanted for element in iface.variables[v].element_names()]
    times = np.arange(STEPS + 1) * step
    make_input = INPUTS.get(name)
    result = simulate_fmu(str(fmu), stop_time=stop, step_size=step, output_interval=step,
                          output=columns, input=make_input(times) if make_input else None)
    rows = np.column_stack([result[c] for c in ["time", *columns]])
    return ["time", *columns], rows[::EVERY]


def stored(name: str) -> tuple[list[str], np.ndarray]:
    """The stored golden output of one FMU: column names and rows."""
    with open(path(name)) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path(name), delimiter=",", skiprows=1, ndmin=2)


def write(name: str, fmu: Path) -> Path:
    columns, rows = simulate(fmu)
    np.savetxt(path(name), rows, delimiter=",", header=",".join(columns), comments="", fmt=f"%.{DIGITS}g")
    return path(name)


def main(names: list[str]) -> int:
    fmus = build.ensure_built()
    for name in names or list(fmus):
        if name not in fmus:
            print(f"unknown FMU {name!r}; the FMUs are {', '.join(fmus)}", file=sys.stderr)
            return 2
        print(write(name, fmus[name]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
