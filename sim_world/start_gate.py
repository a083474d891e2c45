"""Hold the first tick until the simulator's writers have matched the readers they must reach.

A reliable, volatile reader gets only the samples written after *its writer* matched it. The
launcher sees every node's endpoints in its own view of the graph, but two other processes
match each other later, each on its own discovery thread (a fixed wait lost the first ticks of
a loaded run: docs/experiments.md). So the check belongs on the writer's side:
:class:`StartGate` counts, for each of the simulator's publishers named in
``start_subscribers``, the readers matched to that writer (``get_subscription_count``).

The reader's side of a match comes on its own time too: a reader matched late gets back only
what the writer's keep-last history still holds. The launcher waits for that side where a
loss would show, the recorder's (``fuzzy_apf_nav.harness.recorder_ready``); a chain node that
misses tick 0 is answered by the tick published again.

``start_subscribers`` (the simulator's parameter) reads ``TOPIC=N,TOPIC=N``: each topic the
simulator publishes, by its resolved name (``/odom``, ``/range/front``), and the readers it
must have matched. ``''`` means no wait (the default: a graph of the user's own).
"""

import time


def parse_start_subscribers(text):
    """Return ``{topic: count}`` of a ``start_subscribers`` value; ValueError names the fault."""
    wanted = {}
    for item in filter(None, (part.strip() for part in text.split(','))):
        topic, sep, count = item.partition('=')
        topic = topic.strip()
        if not sep or not topic.startswith('/') or not count.strip().isdigit():
            raise ValueError(f"parameter start_subscribers: expected 'TOPIC=N,...' with "
                             f"absolute topic names and whole counts, got {item!r}")
        wanted[topic] = int(count)
    return wanted


class StartGate:
    """Whether each named writer has matched its readers; how long the wait has been."""

    def __init__(self, publishers, wanted, timeout):
        """Gate on ``publishers`` (rclpy publishers) against ``wanted`` (``{topic: count}``).

        A topic of ``wanted`` that none of ``publishers`` writes is a ValueError naming it.
        """
        by_topic = {publisher.topic_name: publisher for publisher in publishers}
        unknown = sorted(set(wanted) - set(by_topic))
        if unknown:
            raise ValueError(f'parameter start_subscribers: the simulator does not publish '
                             f'{", ".join(unknown)} (it publishes {", ".join(sorted(by_topic))})')
        self.writers = {topic: by_topic[topic] for topic in wanted}
        self.wanted = dict(wanted)
        self.timeout = timeout
        self.since = None

    def missing(self):
        """Return ``['/odom (2/3 matched)', ...]``: the writers short of their readers."""
        lacking = []
        for topic, count in self.wanted.items():
            matched = self.writers[topic].get_subscription_count()
            if matched < count:
                lacking.append(f'{topic} ({matched}/{count} matched)')
        return lacking

    def start(self):
        """Begin (or go on) waiting; return ``(open, missing)``.

        ``open`` is True when nothing is missing or the wait passed ``timeout`` wall seconds
        (the caller then warns with ``missing`` and starts anyway).
        """
        if self.since is None:
            self.since = time.monotonic()
        lacking = self.missing()
        timed_out = time.monotonic() - self.since > self.timeout
        if not lacking or timed_out:
            self.since = None
            return True, lacking
        return False, lacking
