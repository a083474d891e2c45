"""Whether the recorder has matched, on its own side, the writers a bag must hold from tick 0.

The simulator holds tick 0 until its writers have matched their readers
(``sim_world.start_gate``), but a match has two sides, each made by its own process's discovery.
A reliable reader that matches its writer only after the writer matched it gets back, through
the writer's retransmissions, only what the writer still holds: its keep-last history. On a
loaded machine the recorder matched the simulator's writers about 20 ticks after they had
matched it, and the bag lacked every simulator topic's first 10 ticks (docs/experiments.md).
The recorder logs its own side as ``<topic>: <n> publisher(s) matched`` on each change
(``nodes/recorder.py``), and which topics it records in its ``recording to ...`` line; the
launcher reads both from ``recorder.log`` and sends tick 0 only when, for each topic of
``BAG_FROM_TICK_0`` that the recorder records, the recorder has matched as many publishers as
the launcher sees.
"""

import re

#: Topics written from tick 0 on: the simulator's and the chain's answers to each tick.
BAG_FROM_TICK_0 = ('/clock', '/odom', '/joint_states', '/ground_truth/pose', '/sim/status',
                   '/range/front', '/range/left', '/range/right', '/scan',
                   '/apf/desired_velocity', '/cmd_vel', '/wheel_command')

# Found anywhere in a line, whatever RCUTILS_CONSOLE_OUTPUT_FORMAT puts before the message.
_MATCHED = re.compile(r'(/\S+): (\d+) publisher\(s\) matched')
_RECORDING = re.compile(r'recording to .*? compression\), (?:\d+ topics: (.*)|topics matching )',
                        re.M)


def recorder_view(log_text):
    """Return ``(recorded, matched)`` from the recorder's log text.

    ``recorded``: the set of topics of its ``recording to`` line, ``None`` before that line,
    or, for ``topics_regex`` (topics subscribed as they appear), the topics it has logged a
    match count for. ``matched``: each topic's last logged count of publishers matched.
    """
    matched = {topic: int(count) for topic, count in _MATCHED.findall(log_text)}
    line = _RECORDING.search(log_text)
    if line is None:
        return None, matched
    if line.group(1) is None:
        return set(matched), matched
    return {topic.strip() for topic in line.group(1).split(',')}, matched


def recorder_lacking(log_text, count_publishers):
    """Return what the recorder has still to match, as ``['/odom (recorder 0/1 ...)', ...]``.

    ``count_publishers(topic)`` is the launcher's count of a topic's publishers. Empty when
    every topic of ``BAG_FROM_TICK_0`` that the recorder records, and that has publishers, is
    matched on the recorder's side by at least that many.
    """
    recorded, matched = recorder_view(log_text)
    if recorded is None:
        return ['the recorder recording (recorder.log)']
    lacking = []
    for topic in BAG_FROM_TICK_0:
        wanted = count_publishers(topic) if topic in recorded else 0
        if wanted and matched.get(topic, 0) < wanted:
            lacking.append(f'{topic} (recorder matched {matched.get(topic, 0)}/{wanted} '
                           'publishers)')
    return lacking
