"""An FMU run alone by this master and by FMPy (``fmpy.simulate_fmu``), output by output, row by row.

Any Co-Simulation FMU, FMI 2.0 or 3.0, over its default experiment (stopped at 10 s at most; an
experiment without a step takes 500 steps), every output FMPy records as a number (arrays element by
element) compared at every communication point. For FMUs from elsewhere, e.g. the Reference FMUs
(modelica/Reference-FMUs, built with cmake)::

    python -m tests.fmpy_agreement DIR_OR_FMU ...

prints one line per FMU and exits 1 where one differs by more than 1e-12
(tests/master/cosim/test_fmpy_agreement.py holds the project's hand-written test FMUs to it).
"""

from __future__ import annotations

import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np
import yaml

TOLERANCE = 1e-12
LONGEST = 10.0  # s: the longest experiment run
STEPS = 500     # where the default experiment gives no step


@dataclass
class Agreement:
    """How one FMU's outputs compare: ``difference`` is the largest over every output and row."""

    fmu: Path
    rows: int
    outputs: int
    difference: float
    differing_rows: int

    def __str__(self) -> str:
        return (f"{self.fmu.name}: {self.rows} rows x {self.outputs} outputs, largest difference "
                f"{self.difference:.3g} ({self.differing_rows} rows differ)")


def experiment(description) -> tuple[float, float, float]:
    """Start, stop and step of the FMU's default experiment, as this comparison runs it."""
    ex = description.defaultExperiment
    start = float(ex.startTime) if ex is not None and ex.startTime is not None else 0.0
    stop = float(ex.stopTime) if ex is not None and ex.stopTime is not None else start + 1.0
    stop = min(stop, start + LONGEST)
    step = float(ex.stepSize) if ex is not None and ex.stepSize else (stop - start) / STEPS
    return start, stop, step


def numeric_outputs(description) -> list[str]:
    return [v.name for v in description.modelVariables
            if v.causality == "output" and v.type not in ("String", "Binary", "Clock")]


def compare(fmu: Path) -> Agreement:
    """Run ``fmu`` alone in both masters over its default experiment and compare."""
    from master import run_file

    description = fmpy.read_model_description(str(fmu))
    start, stop, step = experiment(description)
    outputs = numeric_outputs(description)
    reference = fmpy.simulate_fmu(str(fmu), start_time=start, stop_time=stop, output_interval=step,
                                  output=outputs, fmi_type="CoSimulation")
    with tempfile.TemporaryDirectory() as folder:
        scenario = Path(folder) / "alone.yaml"
        scenario.write_text(yaml.safe_dump({
            "fmus": {"m": str(fmu.resolve())}, "start": start, "stop": stop, "step": step,
            "record": {"variables": [f"m.{name}" for name in outputs]}}))
        result = run_file(scenario)
    if not result.completed:
        raise RuntimeError(f"{fmu.name}: {result.message}")
    theirs, ours = [], []
    for name in outputs:
        values = np.asarray(reference[name], dtype=float).reshape(len(reference), -1)
        columns = [f"m.{name}"] if values.shape[1] == 1 else \
            [f"m.{name}[{i + 1}]" for i in range(values.shape[1])]
        theirs.append(values)
        ours.append(result.frame[columns].to_numpy(dtype=float))
    a, b = np.hstack(ours), np.hstack(theirs)
    if a.shape != b.shape:
        raise RuntimeError(f"{fmu.name}: {a.shape[0]} rows here, {b.shape[0]} in FMPy")
    difference = np.abs(a - b)
    return Agreement(fmu, a.shape[0], a.shape[1], float(difference.max(initial=0.0)),
                     int((difference.max(axis=1, initial=0.0) > 0).sum()))


def co_simulation_fmus(paths: list[str]) -> list[Path]:
    """The FMUs named or inside the folders named that have a Co-Simulation interface."""
    found = []
    for path in map(Path, paths):
        for fmu in sorted(path.glob("*.fmu")) if path.is_dir() else [path]:
            if fmpy.read_model_description(str(fmu)).coSimulation is not None:
                found.append(fmu)
    return found


def main(paths: list[str]) -> int:
    worst = 0.0
    for fmu in co_simulation_fmus(paths):
        agreement = compare(fmu)
        print(agreement, flush=True)
        worst = max(worst, agreement.difference)
    return 1 if worst > TOLERANCE else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
