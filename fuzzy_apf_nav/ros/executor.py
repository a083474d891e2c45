"""The executor every node of the package spins on, and its spin loop.

:func:`make_executor` returns rclpy's events executor (``rclpy.experimental.EventsExecutor``,
C++, which takes each ready entity from a queue the middleware fills) where rclpy has it, and
the single-threaded executor elsewhere. The single-threaded one rebuilds its wait set in Python
on every spin; in a lockstep tick, a chain of five processes, that was most of each hop
(docs/experiments.md, "The events executor in every node").

Contract of :func:`spin_until_shutdown`: it returns when the node's context is shut down
(rclpy's SIGINT or SIGTERM handler does that), and never busy-waits: it spins with a bounded
timeout, because the events executor's own ``spin()`` in the rclpy of Jazzy 7.1 keeps a core at
100 % while idle. An event of an entity destroyed after the middleware queued it raises
``InvalidHandle`` on take; it is dropped with a debug line (:func:`spin_once`). However it
ends (a return, or a KeyboardInterrupt from Ctrl-C), SIGINT and SIGTERM are ignored from then
on and rclpy's signal thread has ended before its executor is freed
(:func:`fuzzy_apf_nav.ros.node_signals.quiet_signals`: that thread may still be triggering the
executor's guard condition).
"""

from rclpy._rclpy_pybind11 import InvalidHandle
from rclpy.executors import SingleThreadedExecutor
from rclpy.logging import get_logger
from rclpy.subscription import Subscription

from fuzzy_apf_nav.ros.node_signals import quiet_signals

#: Wall seconds one spin waits for work at most (how soon a shutdown is seen, when idle).
SPIN_TIMEOUT = 0.5


def make_executor(context=None, events=True):
    """Return rclpy's events executor on ``context``; the single-threaded one without it.

    ``events`` False, or an rclpy without the events executor: the single-threaded executor.
    """
    if not events:
        return SingleThreadedExecutor(context=context)
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        return SingleThreadedExecutor(context=context)
    return EventsExecutor(context=context)


def spin_once(executor, timeout_sec, logger_name='executor'):
    """Spin ``executor`` once; an event of an already destroyed entity is dropped."""
    try:
        executor.spin_once(timeout_sec=timeout_sec)
    except InvalidHandle as error:
        get_logger(logger_name).debug(f'dropped an event of a destroyed entity: {error}')


def takes_events(node):
    """Return False when ``node`` has what rclpy 7.1's events executor cannot take.

    A guard condition (the live view wakes its executor with one from the Foxglove server's
    thread): "Guard conditions not supported". A subscription whose callback takes the message
    info: the executor raises ``SystemError: null argument to internal routine`` at the first
    message (the package's own nodes have none: ``node_tools.subscribe_any_durability``).
    """
    with_info = Subscription.CallbackType.WithMessageInfo
    return not list(node.guards) and all(
        subscription._callback_type != with_info for subscription in node.subscriptions)


def spin_until_shutdown(node):
    """Spin ``node`` until its context ends, on :func:`make_executor`'s executor.

    The events executor of rclpy 7.1 refuses two things the package uses, so a node that has
    either spins on the single-threaded executor (:func:`takes_events`).
    """
    executor = make_executor(node.context, events=takes_events(node))
    executor.add_node(node)
    try:
        while node.context.ok():
            spin_once(executor, SPIN_TIMEOUT, node.get_name())
    finally:
        quiet_signals()     # while the executor (and its SIGINT guard condition) still lives
