"""Run a command in a child process, so that Ctrl-C stops it at once, whatever it computes.

Python handles a signal only between bytecodes of its main thread.  wingctl's
long computations run in compiled code that holds the interpreter lock (the
compiled CasADi integrator, scipy, typst): a Ctrl-C during a long simulation waits for
the call to return, which for a long input takes minutes; worker processes of
a Monte Carlo batch even finish their whole queue first.

So the command line forks.  The child runs the command (in its own process
group, with any worker processes it starts); the parent only waits, and a
waiting Python process handles signals at once.  On SIGINT (Ctrl-C), SIGTERM
or SIGHUP the parent

1. sends SIGINT to the child's process group and waits up to :data:`GRACE`
   seconds (a child in Python code stops cleanly, removing its temporary
   files),
2. sends SIGKILL to whatever is left of the group,
3. removes the temporary files of the command's outputs (outputs are only
   ever written to a temporary file and renamed, :mod:`wingctl.files`, so no
   partial output exists),
4. prints ``wingctl: interrupted`` and returns 130 (128 + the signal).

Ctrl-Z stops the child's group with the parent, and ``fg`` continues both.
A child killed by a signal (e.g. out of memory) is reported on one line
with status 128 + N.
If the terminal stops background writers (``stty tostop``) the child stays in
the parent's group (the terminal's Ctrl-C then reaches its workers itself)
and only the child is signalled.  Without ``os.fork`` (Windows) commands run
in-process.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
import traceback
import warnings
from collections.abc import Callable, Iterable
from pathlib import Path

from ..files import temporary_path

__all__ = ["GRACE", "can_isolate", "run_isolated"]

#: Seconds the child's group gets to stop after SIGINT before SIGKILL.
GRACE = 0.5

_STOP_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")


class _Stop(BaseException):
    """A stop signal reached the waiting parent."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def can_isolate() -> bool:
    """Whether commands can run in a child process here (POSIX, main thread)."""
    return (
        hasattr(os, "fork")
        and hasattr(os, "killpg")
        and threading.current_thread() is threading.main_thread()
    )


def _tostop() -> bool:
    """Whether the controlling terminal stops background processes that write to it."""
    try:
        import termios

        for stream in (sys.stderr, sys.stdout):
            if stream is not None and stream.isatty():
                return bool(termios.tcgetattr(stream.fileno())[3] & termios.TOSTOP)
    except (ImportError, OSError, ValueError, AttributeError):
        pass
    return False


def _flush() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, AttributeError):
            pass


def _child(call: Callable[[], int], own_group: bool) -> None:
    """The child: run ``call`` and leave with its status; never returns."""
    status = 1
    try:
        if own_group:
            os.setpgid(0, 0)
        status = call()
    except SystemExit as exc:
        status = exc.code if isinstance(exc.code, int) else 1
    except BaseException:
        traceback.print_exc()  # WINGCTL_DEBUG re-raises: show it, as in-process would
        status = 1
    finally:
        _flush()
        os._exit(status)


def _signal_group(pid: int, sig: int, own_group: bool) -> None:
    try:
        if own_group:
            os.killpg(pid, sig)
        else:
            os.kill(pid, sig)
    except ProcessLookupError:
        pass


def _stop_child(pid: int, own_group: bool) -> None:
    """SIGINT to the child's group, GRACE s to end, then SIGKILL; reap the child."""
    _signal_group(pid, signal.SIGINT, own_group)
    deadline = time.monotonic() + GRACE
    while time.monotonic() < deadline:
        done, _ = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        time.sleep(0.01)
    # the workers of the group, if any, even when the child itself has ended
    _signal_group(pid, signal.SIGKILL, own_group)
    try:
        os.waitpid(pid, 0)
    except ChildProcessError:
        pass


def _suspend_with(pid: int, own_group: bool) -> Callable:
    """A SIGTSTP handler (Ctrl-Z): stop the child's group, stop, continue it on ``fg``."""

    def handler(signum, frame):
        _signal_group(pid, signal.SIGSTOP, own_group)
        signal.signal(signal.SIGTSTP, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGTSTP)  # stops here until SIGCONT
        signal.signal(signal.SIGTSTP, handler)
        _signal_group(pid, signal.SIGCONT, own_group)

    return handler


def run_isolated(
    call: Callable[[], int], temporaries: Callable[[int], Iterable[Path]] = lambda pid: ()
) -> int:
    """Run ``call`` (a command, returning its exit status) in a child process.

    Parameters
    ----------
    call : callable
        ``() -> int``; it reports its own errors (one line on stderr).
    temporaries : callable
        ``pid -> paths``: the command's outputs; their temporary files of the
        child ``pid`` are removed after an interruption.

    Returns
    -------
    int
        The child's exit status; 130 (128 + signal) after an interruption, or
        128 + N with one line if the child was killed by signal N.
    """
    own_group = not _tostop()
    handlers = {}

    def stop(signum, frame):
        raise _Stop(signum)

    _flush()
    pid = 0
    try:
        for name in _STOP_SIGNALS[1:]:
            sig = getattr(signal, name, None)
            if sig is not None:
                handlers[sig] = signal.signal(sig, stop)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # fork with threads (3.12+)
            pid = os.fork()
        if pid == 0:
            for sig, old in handlers.items():
                signal.signal(sig, old)
            _child(call, own_group)
        if own_group:
            try:
                os.setpgid(pid, pid)  # also here: no signal may reach the old group first
            except OSError:
                pass
            if hasattr(signal, "SIGTSTP"):
                handlers[signal.SIGTSTP] = signal.signal(
                    signal.SIGTSTP, _suspend_with(pid, own_group)
                )
        _, status = os.waitpid(pid, 0)
    except (KeyboardInterrupt, _Stop) as exc:
        signum = exc.signum if isinstance(exc, _Stop) else signal.SIGINT
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C must not orphan it
        try:
            if pid:
                _stop_child(pid, own_group)
                _remove(temporaries(pid), pid)
        finally:
            signal.signal(signal.SIGINT, signal.default_int_handler)
        print("wingctl: interrupted", file=sys.stderr)
        return 128 + int(signum)
    finally:
        for sig, old in handlers.items():
            signal.signal(sig, old)
    _remove(temporaries(pid), pid)  # none is left unless the child was killed
    code = os.waitstatus_to_exitcode(status)
    if code < 0:
        name = signal.Signals(-code).name
        print(f"wingctl: error: the command's process was killed by {name}", file=sys.stderr)
        return 128 - code
    return code


def _remove(outputs: Iterable[Path], pid: int) -> None:
    for path in outputs:
        try:
            temporary_path(path, pid).unlink(missing_ok=True)
        except OSError:
            pass
