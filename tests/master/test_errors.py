"""The errors of exocosim: a message prints as one line; a Ctrl-C that lands inside a finalizer is
remembered, not printed as "Exception ignored"."""

from __future__ import annotations

import gc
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


def test_a_message_prints_as_one_line_whatever_a_users_value_carries():
    assert errors.one_line("extends: file not found: /tmp/\r0\nx\ty") == \
        "extends: file not found: /tmp/\\r0\\nx\\ty"
    assert errors.one_line("q = 12.5° (ψ)") == "q = 12.5° (ψ)"  # printable text stays as it is
