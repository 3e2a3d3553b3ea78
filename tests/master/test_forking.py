"""master/forking.py: a forked child runs its work and exits, and never returns into the caller."""

from __future__ import annotations

import os
import signal

from master import errors, forking

ARMED: list[bool] = []   # while set, every forked child is sent SIGTERM the instant it exists


def _terminate_at_once() -> None:
    if ARMED:
        os.kill(os.getpid(), signal.SIGTERM)


os.register_at_fork(after_in_child=_terminate_at_once)


def exit_code(pid: int) -> int:
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status)


def test_the_child_exits_with_what_its_work_returns():
    assert exit_code(forking.fork(lambda: 7)) == 7


def test_a_child_that_fails_exits_as_interrupted_and_says_why(capfd):
    def broken() -> int:
        raise ValueError("no figures today")

    assert exit_code(forking.fork(broken)) == errors.EXIT_INTERRUPTED
    assert "ValueError: no figures today" in capfd.readouterr().err


def test_a_sigterm_at_the_instant_of_the_fork_ends_the_child_inside_its_work(tmp_path):
    # As `exocosim` has it, SIGTERM raises KeyboardInterrupt; one that arrived before the child
    # was inside its work would send it back into the caller's code: here, to write `escaped`.
    parent = os.getpid()
    escaped = tmp_path / "escaped"
    previous = signal.signal(signal.SIGTERM, errors.interrupt)
    ARMED.append(True)
    try:
        pid = forking.fork(lambda: 0)
        if os.getpid() != parent:
            escaped.write_text("the child returned into the caller")
            os._exit(0)
    finally:
        ARMED.clear()
        signal.signal(signal.SIGTERM, previous)
    assert exit_code(pid) == errors.EXIT_INTERRUPTED   # ended by the signal, not by its work
    assert not escaped.exists()


def test_end_closes_the_pipes_a_child_waits_on_before_it_waits_for_the_child():
    reader, writer = os.pipe()

    def waits() -> int:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)   # only the closed pipe can end it
        os.close(writer)
        os.read(reader, 1)   # b"" once the parent's end is closed
        return 5

    pid = forking.fork(waits)
    os.close(reader)
    forking.end([pid], [writer])   # returns: the child saw its pipe closed and ended
    try:
        os.kill(pid, 0)
        alive = True
    except ProcessLookupError:
        alive = False
    assert not alive
