"""Ctrl-C and SIGTERM over a node's life: one Ctrl-C stops it, and its stop never crashes.

Hazards that ended a node stopped cleanly as a crash, each only now and then:

- **rclpy's signal thread** (Jazzy). rclpy's C handler of SIGINT and SIGTERM wakes a thread of
  its own, which triggers every executor's SIGINT guard condition and then shuts the contexts
  down. It walks the list of those guard conditions with no lock against an executor freed
  meanwhile (which finalizes its guard condition and frees the old list): a node whose
  executor was freed while the thread still walked the list died by SIGSEGV (once in 60 stops
  of the live view here, and in a CI run). :func:`quiet_signals` ends that thread, joined,
  before the executor may be freed.
- **A second Ctrl-C.** Python's own handler raises KeyboardInterrupt at every SIGINT: one
  that lands in a finalizer while the first is being handled is printed as an ignored
  exception, and one pending when SIGINT is set to ``SIG_IGN`` is printed as "Signal 2 ignored
  due to race condition" (2 of 40 double Ctrl-Cs here). :func:`interrupt_once` raises at the
  first SIGINT only; :func:`quiet_signals` takes later signals with a handler that does
  nothing, and :func:`settle_before_exit` ignores them only once nothing is pending.
- **CPython 3.12's record of an unhandled Ctrl-C.** A KeyboardInterrupt that leaves an
  ``exec`` or ``eval`` of a string (dataclasses and named tuples build their methods so, at
  import and at construction) is recorded as unhandled even when the caller catches it; a
  process run as ``python -m`` then ends by SIGINT (exit code -2, no traceback) after it
  returned 0. Seen here in 7 of 12 live views stopped 10 ms after they began to listen.
  :func:`settle_before_exit` clears the record.

Only the standard library is imported here (rclpy when :func:`quiet_signals` first needs it),
so that a console script can take Ctrl-C before the node's own imports (``nodes.entry``).
"""

import signal

#: The signals a node stops on.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)

#: Whether :func:`quiet_signals` has ended rclpy's signal thread in this process.
_rclpy_thread_ended = False


def _take_quietly(signum, frame):
    """Take a signal and do nothing (also one that was already pending)."""


def _first_interrupt(signum, frame):
    """Raise KeyboardInterrupt, and take every later SIGINT quietly."""
    signal.signal(signal.SIGINT, _take_quietly)
    raise KeyboardInterrupt


def interrupt_once():
    """From now on the first SIGINT raises KeyboardInterrupt, and later ones nothing.

    Only where Python's own handler is in place: a SIGINT left ignored (a background job of a
    non-interactive shell) stays ignored. Call it before ``rclpy.init``, which chains its
    handler to the one it finds (replacing the handler after would unhook rclpy's).
    """
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _first_interrupt)


def quiet_signals():
    """Take SIGINT and SIGTERM quietly from now on, and end rclpy's signal thread (joined).

    A KeyboardInterrupt that lands before then is taken and the steps done again. Idempotent.
    rclpy's handlers are replaced before they are uninstalled, so that no signal reaches its
    thread while it is being joined; uninstalling them then leaves the replacements in place
    (rclpy puts back a handler it finds not its own). Without rclpy's handlers (a node
    initialised with ``SignalHandlerOptions.NO``) only the handlers are replaced. A signal
    left ignored stays ignored.
    """
    global _rclpy_thread_ended
    while True:
        try:
            for signum in STOP_SIGNALS:
                if signal.getsignal(signum) is not signal.SIG_IGN:
                    signal.signal(signum, _take_quietly)
            if not _rclpy_thread_ended:
                from rclpy.signals import (get_current_signal_handlers_options,
                                           SignalHandlerOptions, uninstall_signal_handlers)
                if get_current_signal_handlers_options() != SignalHandlerOptions.NO:
                    uninstall_signal_handlers()
            _rclpy_thread_ended = True
            return
        except KeyboardInterrupt:
            pass


def settle_before_exit():
    """Leave SIGINT and SIGTERM ignored, and clear CPython's record of an unhandled Ctrl-C.

    For the end of a node's process, after its shutdown: the interpreter's finalization puts
    the default action back where a Python handler is set, so a late SIGINT would end the
    process by SIGINT; an ignored one stays ignored. The record: every ``exec`` of a string
    resets it before it runs and sets it only when a KeyboardInterrupt leaves it, so one that
    completes clears it.
    """
    for signum in STOP_SIGNALS:
        if signal.getsignal(signum) in (_take_quietly, _first_interrupt):
            signal.signal(signum, signal.SIG_IGN)
    exec('pass', {})
