"""The errors of exocosim: a message prints as one line; a Ctrl-C that lands inside a finalizer is
remembered, not printed as "Exception ignored"; one that lands at the instant of a fork reaches the
new process once it has its own handlers."""

from __future__ import annotations

import gc
import multiprocessing
import os
import signal
import subprocess
import sys
import textwrap

import pytest

from master import errors


def _finalize_during_interrupt() -> str:
    """What a child running under exocosim's hooks prints when SIGINT arrives inside a __del__."""
    program = textwrap.dedent("""
        import gc, signal, sys
        import master.errors as errors

        class Finalized:
            def __del__(self):
                errors.interrupt(signal.SIGINT)   # the signal arriving while this runs

        sys.unraisablehook = errors.unraisable
        Finalized()
        gc.collect()
        print("remembered" if errors.interrupt_requested() else "lost")
        errors.check_interrupt()
    """)
    done = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, timeout=60)
    return done.stdout + "|" + done.stderr


def test_an_interrupt_inside_a_finalizer_is_remembered_and_raised_again_without_a_message():
    out, err = _finalize_during_interrupt().split("|", 1)
    assert out.strip() == "remembered"
    assert "Exception ignored" not in err
    assert err.strip().splitlines()[-1] == "KeyboardInterrupt"   # raised again by check_interrupt


def test_any_other_unraisable_error_still_reaches_pythons_hook(capsys, monkeypatch):
    seen = []
    monkeypatch.setattr(sys, "__unraisablehook__", seen.append)
    monkeypatch.setattr(sys, "unraisablehook", errors.unraisable)

    class Broken:
        def __del__(self):
            raise RuntimeError("a real fault")

    Broken()
    gc.collect()
    assert [type(h.exc_value) for h in seen] == [RuntimeError]


@pytest.fixture(autouse=True)
def _no_interrupt_left_behind():
    yield
    errors.interrupt_handled()


ARMED: list[bool] = []   # while set, every forked child is sent SIGTERM the instant it exists


def _terminate_at_once() -> None:
    if ARMED:
        os.kill(os.getpid(), signal.SIGTERM)


os.register_at_fork(after_in_child=_terminate_at_once)


def _works(escaped) -> None:
    errors.own_interrupts()
    escaped.write_text("ran on after the signal")


def test_a_sigterm_at_the_instant_of_a_fork_reaches_the_child_once_it_has_its_own_handlers(tmp_path):
    # As `exocosim` has it, SIGTERM raises KeyboardInterrupt; one that arrives before the child has
    # its own handlers is raised in code that is not the child's work, and lost there (the work
    # then runs on). Held back across the fork, it ends the child before its work.
    escaped = tmp_path / "escaped"
    process = multiprocessing.get_context("fork").Process(target=_works, args=(escaped,))
    previous = signal.signal(signal.SIGTERM, errors.interrupt)
    ARMED.append(True)
    try:
        with errors.interrupts_held():
            process.start()
    finally:
        ARMED.clear()
        signal.signal(signal.SIGTERM, previous)
    process.join()
    assert process.exitcode == -signal.SIGTERM
    assert not escaped.exists()


def test_a_message_prints_as_one_line_whatever_a_users_value_carries():
    assert errors.one_line("extends: file not found: /tmp/\r0\nx\ty") == \
        "extends: file not found: /tmp/\\r0\\nx\\ty"
    assert errors.one_line("q = 12.5° (ψ)") == "q = 12.5° (ψ)"  # printable text stays as it is
