"""SIGTERM as Ctrl-C: a batch system's stop (or `kill`) ends a long command the way Ctrl-C does,
so what is finished is kept and one line says how to go on; the exit status then says which
signal it was (`exit_status`: 130 for Ctrl-C, 143 for SIGTERM, the shells' 128 + signal).

The handlers also record the interrupt they raise (`signal_received`): a signal that lands
while a C extension is converting a call's arguments (pybind11, MuJoCo's bindings) has its
interrupt swallowed and turned into that call's own error (a TypeError "incompatible function
arguments"), which the command then reports as the interrupt it was."""

from __future__ import annotations

import signal

__all__ = ["Terminated", "terminate_as_interrupt", "restore", "exit_status", "signal_received"]


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C's `KeyboardInterrupt` would be (and caught with it)."""


#: The interrupts the handlers raised since `terminate_as_interrupt` (`signal_received`).
_received: list[KeyboardInterrupt] = []


def _raise_terminated(signum, frame):
    _received.append(Terminated())
    raise _received[-1]


def _raise_interrupt(signum, frame):
    _received.append(KeyboardInterrupt())
    raise _received[-1]


def terminate_as_interrupt():
    """Make SIGTERM raise `Terminated` (a `KeyboardInterrupt`) and Ctrl-C its
    `KeyboardInterrupt`, each recorded (`signal_received`); returns the previous handlers for
    `restore` (None off the main thread, where signals cannot be set: nothing changes there).
    Ctrl-C is taken over only from Python's own handler: a command started with SIGINT ignored
    (a shell's background job) keeps ignoring it."""
    try:
        previous_term = signal.signal(signal.SIGTERM, _raise_terminated)
    except ValueError:
        return None
    previous_int = signal.getsignal(signal.SIGINT)
    if previous_int is signal.default_int_handler:
        signal.signal(signal.SIGINT, _raise_interrupt)
    _received.clear()
    return previous_term, previous_int


def restore(previous) -> None:
    """Put back the handlers `terminate_as_interrupt` replaced (one set outside Python, which
    Python cannot name, is left as it is)."""
    if previous is None:
        return
    for signum, handler in zip((signal.SIGTERM, signal.SIGINT), previous):
        if handler is not None:
            signal.signal(signum, handler)


def signal_received() -> KeyboardInterrupt | None:
    """The first interrupt a SIGTERM or Ctrl-C raised since `terminate_as_interrupt`, or None:
    what an error that came after it is reported as."""
    return _received[0] if _received else None


def exit_status(interrupt: KeyboardInterrupt) -> int:
    """128 + the signal that stopped the command: 143 for SIGTERM, 130 for Ctrl-C (SIGINT)."""
    return 128 + (signal.SIGTERM if isinstance(interrupt, Terminated) else signal.SIGINT)
