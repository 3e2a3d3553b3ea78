"""The figures and summary of the paper's evaluation from result files (``exocosim report``).

PNG figures equivalent to the paper's (Kuehn et al. 2018):

- ``fig06_coupling_stiffness.png``: offset H_c - E_c over time and its peak vs. the coupling stiffness;
- ``fig06_paper_y.png``: Fig. 6 as the paper plots it, y of H_c and of E_c over time per stiffness;
- ``fig_scapulohumeral_rhythm.png``: the scapula's upward rotation against humeral elevation, of the
  demonstration and the main run, beside the slope of de Groot & Brand (2001);
- ``fig08_pca.png``: explained variance and reconstruction error of the synergies for s = 1..12;
- ``fig09_latent_tracking.png``: q_L desired and simulated, the drilling windows shaded, the process wrench;
- ``fig10_muscle_effort.png``: ξ per muscle for the assistance / process combinations (eq. 16);
- ``fig11_joint_angles.png``: the 12 joint angles of the demonstration, latent and joint-space control;
- ``fig_shoulder_stability.png``: the glenohumeral joint reaction |F_GH| and its angle from the
  glenoid axis (DAS3's rim) along the task, for every run that recorded them;
- ``fig10_static_optimum.png``, beside Fig. 10: the controller's ξ per muscle against the static
  optimum's of the same motion (master/paper/static_optimization.py) and the correlation of their
  activations over time, for the runs of Fig. 10 that recorded human.q_H, human.qd_H and human.u;

and ``summary.md`` with the numbers. Each figure is drawn from those of the given runs it needs
(master/paper/analysis.py recognises them), so a single latent-control run already gives Fig. 8, 9, 10, 11.
"""

from __future__ import annotations

import functools
import io
from pathlib import Path

import pandas as pd

import master.output_folder as output_folder
import master.paper.human_declaration as human_declaration
import master.paper.report.figures as figures
import master.paper.report.summary as summary
from master.cosim import tables
from master.errors import UsageError
from master.paper import analysis, outcomes
from master.paper.analysis import AnalysisError, Run
from master.paper.demonstration import SYNERGY_FILE
from master.paper.report.selection import effort_cases, main_run, pick, stability_runs
from master.paper.side_by_side import SideBySide
from master.paper.synergies import Synergies


def static_optima(cases: dict[tuple[bool, bool], Run]) -> dict[tuple[bool, bool], pd.DataFrame]:
    """Per Fig. 10 run that recorded the motion and u: the effort table of its static optimum
    (master.paper.static_optimization.effort_table), with the reserves it needed as ``reserves``."""
    from master.paper import static_optimization

    optima = {}
    for key, run in cases.items():
        if not all(f"{name}[1]" in run.frame for name in ("human.q_H", "human.qd_H", "human.u")):
            continue
        try:
            # The report shows its activations, not its joint reaction (the run's own is shown).
            optimum = static_optimization.from_result(run.result, joint_reaction=False)
        except UsageError:  # e.g. a wrench on the hand that the run did not record
            continue
        table = static_optimization.effort_table(optimum, run.result)
        table.attrs["reserves"] = optimum.reserves_needed()
        optima[key] = table
    return optima


def warm_up() -> None:
    """Load what every figure needs before any is drawn: the modules that reading a result and its
    tables and the figures load when they need them, and matplotlib's font, renderer and PNG
    writer. A process that then makes the figures side by side (``exocosim run``'s, while its run
    goes on) gives each figure's process all of them."""
    import mujoco  # noqa: F401 - the scapulohumeral rhythm's kinematics
    import pyarrow.csv  # noqa: F401 - the tables, as master.cosim.tables reads them
    import pyarrow.pandas_compat  # noqa: F401 - a result, as master.cosim.results reads it

    from master.cosim import arrow_columns, binding  # noqa: F401 - the tables; a run's wiring
    from master.paper import shoulder_rhythm, static_optimization  # noqa: F401

    human_declaration.human()
    fig, ax = figures.plt.subplots(figsize=(1, 1), dpi=figures.DPI)
    ax.set_title("warm-up")
    fig.savefig(io.BytesIO(), format="png")
    figures.plt.close(fig)


def report(paths: list[Path], out_dir: Path, joint_span: float = figures.JOINT_SPAN) -> list[Path]:
    """Write every figure the given results allow, and the summary, into ``out_dir``; the joint
    angles' panels span at least ``joint_span`` degrees (0: matplotlib's automatic range)."""
    loaded = [analysis.load_run(p) for p in paths]
    runs = [r for r in loaded if r.result.completed]
    failed = [r for r in loaded if not r.result.completed]
    out_dir.mkdir(parents=True, exist_ok=True)
    side_by_side = SideBySide()
    _begin(side_by_side, runs, failed, out_dir, joint_span)
    made = side_by_side.run()
    summary_path = out_dir / "summary.md"
    return sorted(p for p in made if p != summary_path) + [summary_path]


def _begin(side_by_side: SideBySide, runs: list[Run], failed: list[Run], out_dir: Path,
           joint_span: float) -> None:
    """Give every figure the runs allow, and the summary, the longest first."""
    main = main_run(runs)
    synergies = Synergies.load(main.table_file("human.q_Ld").parent / SYNERGY_FILE) if main else None
    cases = effort_cases(runs)
    _read_tables(runs)
    # The static optimum, which its figure and the summary both need.
    side_by_side.add(static_optimum_and_summary, runs, failed, synergies, cases, out_dir)
    if main:
        controllers = {"latent": main}
        joint = pick(runs, "joint", main.exoskeleton, main.process)
        if joint:
            controllers["joint"] = joint
        side_by_side.add(functools.partial(figures.figure_joints, span=joint_span), controllers,
                         synergies.joints, out_dir / "fig11_joint_angles.png")
    if cases:
        side_by_side.add(figures.figure_effort, cases, out_dir / "fig10_muscle_effort.png")
    sweep = [r for r in runs if r.is_stiffness_run]
    if sweep:
        side_by_side.add(figures.figure_stiffness, sweep, out_dir / "fig06_coupling_stiffness.png")
        side_by_side.add(figures.figure_stiffness_paper, sweep, out_dir / "fig06_paper_y.png")
    if main:
        side_by_side.add(figures.figure_latent_tracking, main, synergies.s,
                         out_dir / "fig09_latent_tracking.png")
        side_by_side.add(figures.figure_rhythm, main, out_dir / "fig_scapulohumeral_rhythm.png")
        side_by_side.add(figures.figure_pca, synergies, out_dir / "fig08_pca.png")
    stability = stability_runs(runs)
    if stability:
        side_by_side.add(figures.figure_shoulder, stability, out_dir / "fig_shoulder_stability.png")


def _read_tables(runs: list[Run]) -> None:
    """Read the tables that fed the runs and their demonstrations once, before the figures' processes
    are forked: they then inherit them (master.cosim.tables keeps what it read) rather than each
    reading its own."""
    for run in runs:
        files = [Path(table["file"]) for table in run.tables()]
        try:
            files.append(analysis.demonstration_file(run))
        except AnalysisError:   # a run without a demonstration: its figures say so
            pass
        for path in files:
            if path.is_file():
                tables.read(path)


def static_optimum_and_summary(runs: list[Run], failed: list[Run], synergies: Synergies | None,
                               cases: dict[tuple[bool, bool], Run], out_dir: Path) -> list[Path]:
    """The static optimum of the Fig. 10 runs, its figure (where there is one) and the summary."""
    static = static_optima(cases)
    written = [figures.figure_static_optimum(static, out_dir / "fig10_static_optimum.png")] \
        if static else []
    measured = [outcomes.outcomes(run) for run in runs]
    for run, values in zip(runs, measured):   # each run's outcomes also in its own sidecar
        outcomes.write_sidecar(run, values)
    summary_path = out_dir / "summary.md"
    output_folder.replace_text(summary_path,
                               summary.summary(runs, failed, synergies, static, measured))
    return written + [summary_path]
