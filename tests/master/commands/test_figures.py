"""master/commands/figures.py: the process that makes a run's figures, started before the run; the
paper's figures are found through the applications' registry (master/applications.py)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import master
from master import applications
from master.commands import figures
from master.errors import ExocosimError
from master.paper.analysis import AnalysisError
from tests.master.paper.synthetic_results import drilling_run

DRILLING = Path(__file__).resolve().parents[3] / "scenarios" / "drilling.yaml"


def ended(pid: int) -> bool:
    """Gone, or a zombie that its new parent (the system's init) has not reaped yet."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    except FileNotFoundError:
        return True


PAPER_FIGURES = applications.figures_for(master.load_scenario(DRILLING))


def test_the_paper_scenario_has_the_reports_figures():
    assert PAPER_FIGURES is not None and PAPER_FIGURES.module == "master.paper.report"


def test_the_process_makes_the_figures_and_summary_of_a_result_file(tmp_path):
    drilling_run(tmp_path, "exo")
    with figures.FigureProcess(PAPER_FIGURES) as process:
        written = process.make(tmp_path / "exo.csv")
    assert [p.name for p in written] == ["fig08_pca.png", "fig09_latent_tracking.png",
                                         "fig10_muscle_effort.png", "fig11_joint_angles.png",
                                         "fig_scapulohumeral_rhythm.png", "summary.md"]
    assert all(p.parent == tmp_path and p.stat().st_size > 0 for p in written)


def test_a_report_that_cannot_be_made_is_a_one_line_error(tmp_path, monkeypatch):
    def lacking(module, result_file):
        raise AnalysisError(f"{result_file.name}: human.q_L was not recorded")

    monkeypatch.setattr(figures, "_report", lacking)   # the child is forked with it
    with figures.FigureProcess(PAPER_FIGURES) as process:
        with pytest.raises(ExocosimError, match=r"^run.csv: human.q_L was not recorded$"):
            process.make(tmp_path / "run.csv")


def test_the_process_ends_when_the_run_gives_it_no_result():
    with figures.FigureProcess(PAPER_FIGURES) as process:
        pid = process._process.pid
    assert ended(pid)


def test_an_interrupted_run_ends_the_process():
    with pytest.raises(KeyboardInterrupt):
        with figures.FigureProcess(PAPER_FIGURES) as process:
            pid = process._process.pid
            raise KeyboardInterrupt
    assert ended(pid)


def test_a_run_interrupted_while_the_figures_are_drawn_ends_their_processes_at_once(tmp_path,
                                                                                   monkeypatch):
    import signal
    import time

    def drawing(module, result_file):   # as the report draws: in a process of its own as well
        if os.fork() == 0:
            (tmp_path / f"{os.getpid()}.pid").touch()
            time.sleep(30)
            os._exit(0)
        (tmp_path / f"{os.getpid()}.pid").touch()
        time.sleep(30)

    def interrupt(signum, frame):   # once both are at work
        if len(list(tmp_path.glob("*.pid"))) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(figures, "_report", drawing)   # the process is forked with it
    previous = signal.signal(signal.SIGALRM, interrupt)
    signal.setitimer(signal.ITIMER_REAL, 0.2, 0.2)
    start = time.monotonic()
    try:
        with pytest.raises(KeyboardInterrupt):
            with figures.FigureProcess(PAPER_FIGURES) as process:
                process.make(tmp_path / "run.csv")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    drawers = [int(p.stem) for p in tmp_path.glob("*.pid")]
    deadline = time.monotonic() + 5   # the one forked by the figures' process is not ours to wait for
    while not all(ended(pid) for pid in drawers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert len(drawers) == 2 and all(ended(pid) for pid in drawers)
    assert time.monotonic() - start < 20


def test_a_run_killed_outright_leaves_no_figures_process_and_no_traceback(tmp_path):
    import subprocess
    import sys

    script = (f"import os, signal, master\n"
              f"from master import applications\n"
              f"from master.commands import figures\n"
              f"drawn = applications.figures_for(master.load_scenario({str(DRILLING)!r}))\n"
              f"process = figures.FigureProcess(drawn)\n"
              f"print(process._process.pid, flush=True)\n"
              f"os.kill(os.getpid(), signal.SIGKILL)\n")
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    # Its output ends once every process that holds it has: the run, and the figures' process
    # once it has seen the run's end of the pipe closed.
    out, err = child.communicate(timeout=120)
    assert child.returncode == -9 and out.strip()
    assert ended(int(out)) and "Traceback" not in err, err
