"""Runs fanned out over a ``dask.distributed`` cluster, or in this process (the reference).

Every command that runs many worlds (``bench``, ``tune-nav``) hands its tasks to a
:class:`Fanout`, opened by :func:`fanout`:

- ``scheduler`` (``--scheduler tcp://HOST:PORT``): a client of that running cluster, started with
  the two set-up commands ``dask scheduler`` and ``dask worker tcp://HOST:PORT`` (each worker
  on a machine where this package is installed, ``docs/tuning.md``);
- else ``jobs`` > 1 (``--jobs N``): an embedded ``LocalCluster`` of ``jobs`` worker processes
  of one thread each, no dashboard, its logs quiet, closed with the command;
- else (``--jobs 1``): no cluster, each task run here in turn when its result is asked for.

A task is a pure function of what is submitted (``pure=False`` only gives each submission its
own key): no state is shared between tasks, so a result does not depend on the worker, the
number of workers or the order. A task whose function raises is tried again ``retries`` times;
a task on a worker that dies is moved to another by the scheduler, and given up (``KilledWorker``)
only after it was on ``distributed.scheduler.allowed-failures`` workers that died. What still
fails comes back as a :class:`Completed` with its ``reason`` and no value: never dropped.
"""

import argparse
from contextlib import contextmanager, ExitStack
from dataclasses import dataclass
import logging
import os
import signal
import threading

#: How many times a task whose function raised is submitted again before it counts as failed.
RETRIES = 1
#: Dask settings of the embedded cluster's workers: no statistical profiler (it samples the
#: running task's stack every 10 ms), and the event loop's tick, system and memory monitors
#: woken seldom. With the defaults a closed-loop run took 25-75 % more CPU in a worker
#: than in this process (docs/experiments.md); with these, the same.
QUIET_WORKERS = {'distributed.worker.profile.enabled': False,
                 'distributed.admin.tick.interval': '1s',
                 'distributed.admin.system-monitor.interval': '5s',
                 'distributed.worker.memory.monitor-interval': '1s'}


@dataclass(frozen=True)
class Completed:
    """One finished task: the ``tag`` and ``index`` it was submitted with, its value or reason.

    ``reason`` is '' when the task returned ``value``; else it says why it failed (the
    exception's type and text, e.g. ``KilledWorker: ...``) and ``value`` is None.
    """

    tag: object
    index: int
    value: object = None
    reason: str = ''


def failure_text(error):
    """Return the one-line reason of a task's exception: ``Type: message``."""
    text = str(error).strip().splitlines()
    return f'{type(error).__name__}: {text[0] if text else ""}'.rstrip(': ')


class InProcess:
    """The fan-out of ``--jobs 1`` with no scheduler: each task runs here, in submission order."""

    workers = 1

    def __init__(self, function, **keywords):
        """Run ``function(item, **keywords)`` for each submitted item."""
        self.function, self.keywords = function, keywords
        self.queue = []

    def submit(self, tag, items):
        """Queue ``items`` under ``tag``; they run when :meth:`completed` reaches them."""
        self.queue += [(tag, index, item) for index, item in enumerate(items)]

    def pending(self):
        """Return how many submitted tasks have not completed yet."""
        return len(self.queue)

    def completed(self):
        """Yield a :class:`Completed` per task, running each now (an exception is its reason)."""
        while self.queue:
            tag, index, item = self.queue.pop(0)
            try:
                yield Completed(tag, index, self.function(item, **self.keywords))
            except Exception as error:  # noqa: B902 - a failed task is reported, never lost
                yield Completed(tag, index, reason=failure_text(error))

    def cancel(self):
        """Forget the tasks not run yet."""
        self.queue.clear()


class DaskFanout:
    """Tasks on a ``distributed.Client``: submitted with retries, yielded as they complete."""

    def __init__(self, client, function, retries=RETRIES, **keywords):
        """Submit ``function(item, **keywords)`` per item through ``client``."""
        from distributed import as_completed
        self.client, self.function, self.keywords = client, function, keywords
        self.retries = retries
        self.places = {}
        self.stream = as_completed(loop=client.loop)

    @property
    def workers(self):
        """Return the number of workers the scheduler has now (at least 1)."""
        return max(1, len(self.client.scheduler_info(n_workers=-1).get('workers', {})))

    def submit(self, tag, items):
        """Submit every item of ``items`` under ``tag`` (its index is its place in ``items``)."""
        for index, item in enumerate(items):
            future = self.client.submit(self.function, item, pure=False, retries=self.retries,
                                        **self.keywords)
            self.places[future.key] = (tag, index)
            self.stream.add(future)

    def pending(self):
        """Return how many submitted tasks have not been yielded yet."""
        return len(self.places)

    def completed(self):
        """Yield a :class:`Completed` per task as it finishes, whatever the order."""
        while self.places:
            future = next(self.stream)
            tag, index = self.places.pop(future.key)
            if future.status == 'finished':
                try:
                    yield Completed(tag, index, future.result())
                    continue
                except Exception as error:  # noqa: B902 - lost on the way back: reported
                    reason = failure_text(error)
            elif future.status == 'error':
                reason = failure_text(future.exception())
            else:
                reason = f'the cluster gave the task up ({future.status})'
            future.release()
            yield Completed(tag, index, reason=reason)

    def cancel(self):
        """Cancel the tasks still pending (a stopped study or bench)."""
        futures = list(self.stream.futures)
        self.places.clear()
        self.stream.clear()
        if futures:
            self.client.cancel(futures)


@contextmanager
def dask_client(jobs=1, scheduler=None):
    """Yield a ``distributed.Client``: of ``scheduler``, or of a new LocalCluster of ``jobs``.

    The embedded cluster has ``jobs`` worker processes (spawned, so they import this package
    afresh) of one thread each, ignoring SIGINT (:func:`sigint_ignored`) and quiet
    (:data:`QUIET_WORKERS`), its scheduler's HTTP server on a free local port and its logs
    silenced (a failure is reported in its task's result); it is closed on exit.
    """
    from distributed import Client, LocalCluster
    if scheduler:
        client = Client(scheduler, set_as_default=False)
        try:
            yield client
        finally:
            client.close()
        return
    import dask
    with sigint_ignored(), dask.config.set(QUIET_WORKERS):   # the workers inherit both
        # the scheduler serves HTTP even without a dashboard: on a free local port, not 8787
        cluster = LocalCluster(n_workers=max(1, int(jobs)), threads_per_worker=1,
                               processes=True, dashboard_address='127.0.0.1:0',
                               silence_logs=logging.CRITICAL)
    with cluster, Client(cluster, set_as_default=False) as client:
        yield client


@contextmanager
def sigint_ignored():
    """Ignore SIGINT inside the block (in the main thread; elsewhere change nothing).

    Processes started inside inherit it, so the workers of an embedded cluster are not killed
    by a Ctrl-C meant for the command, which then closes them itself.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextmanager
def fanout(function, jobs=1, scheduler=None, client=None, **keywords):
    """Yield a fan-out of ``function(item, **keywords)`` over the chosen cluster (module text).

    ``client``: an open ``distributed.Client`` to use (kept open); else ``scheduler``'s, else
    an embedded cluster of ``jobs`` workers when ``jobs`` > 1, else :class:`InProcess`.
    Pending tasks are cancelled on exit (an interrupted command leaves none running).
    """
    if client is None and not scheduler and int(jobs) <= 1:
        yield InProcess(function, **keywords)
        return
    with ExitStack() as stack:
        if client is None:
            client = stack.enter_context(dask_client(jobs, scheduler))
        spread = DaskFanout(client, function, **keywords)
        stack.callback(spread.cancel)
        yield spread


def scheduler_address(text):
    """Return ``--scheduler``'s address, ``PROTOCOL://HOST:PORT`` (``tcp://`` when omitted).

    ``argparse.ArgumentTypeError`` saying what is expected for anything else.
    """
    address = str(text).strip()
    protocol, _, rest = address.rpartition('://')
    host, _, port = rest.rpartition(':')
    if not host or not port.isdigit() or not 0 < int(port) < 65536 or '/' in host:
        raise argparse.ArgumentTypeError(
            f'--scheduler: expected a scheduler address tcp://HOST:PORT, got {text!r}')
    return f'{protocol or "tcp"}://{host}:{port}'


def job_count(text):
    """Return ``--jobs`` as an integer >= 1, or refuse it naming the option."""
    try:
        jobs = int(text)
    except ValueError:
        jobs = 0
    if jobs < 1:
        raise argparse.ArgumentTypeError(f'--jobs: expected a whole number >= 1, got {text!r}')
    return jobs


def add_cluster_options(parser):
    """Add ``--jobs N`` (default: all cores) and ``--scheduler ADDRESS`` to ``parser``."""
    parser.add_argument('--jobs', type=job_count, default=os.cpu_count() or 1,
                        help='worker processes of the embedded dask cluster (default: all '
                             'cores; 1 runs in this process)')
    parser.add_argument('--scheduler', type=scheduler_address, metavar='tcp://HOST:PORT',
                        help='run on this running dask scheduler instead (its workers; '
                             '--jobs is then not used)')


def cluster_text(jobs, scheduler=None):
    """Return where the runs went, for the summary line: ``2 jobs`` or the scheduler."""
    return f'scheduler {scheduler}' if scheduler else f'{jobs} jobs'
