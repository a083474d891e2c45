"""Where a lockstep tick's wall time goes in the ROS graph: a per-hop breakdown.

A lockstep tick is a chain of messages, each sent by one process when the one before it arrived:

``wheel_command k-1`` -> (simulator: physics step) -> ``/clock k`` -> (simulator: joints, ranges)
-> ``odom k`` -> (planner) -> ``apf/desired_velocity k`` -> (fuzzy controller) -> ``cmd_vel k``
-> (pid controller) -> ``wheel_command k`` -> ...

:class:`HopProbe` is a listener on the run's domain (in the process that starts the launcher,
so no node of the graph is changed): for each message of those topics it keeps the DDS
*source timestamp*, the wall time at which the sender's ``publish`` call wrote it. Every
process of the graph runs on this machine, so the stamps share one clock, and the time between
two consecutive links of the chain is the hop of the process that sends the second: its
transport in, its callbacks and its work. ``/sim/status`` (the simulator's last message of a
tick) closes the simulator's publishing. :func:`hop_breakdown` pairs the links by the tick's
stamp (``cmd_vel`` is a bare Twist: it is the one sent between the tick's desired velocity and
its wheel command) and returns mean, p50 and p99 per hop in milliseconds.

The probe is one more subscriber of each topic; it costs the publishers one more delivery,
as the recorder does. It takes the run's discovery profile (``harness.dds_profile``), since the
launcher does not wait for it before the first tick.
"""

import threading

import numpy as np

#: The chain of one tick: (hop name, from link, to link). A link is a topic's message of
#: tick k (``next odom`` that of tick k+1).
HOPS = (
    ('simulator: step', 'wheel_command', 'next clock'),
    ('simulator: clock to odom', 'clock', 'odom'),
    ('simulator: odom to status', 'odom', 'status'),
    ('planner', 'odom', 'desired_velocity'),
    ('fuzzy_controller', 'desired_velocity', 'cmd_vel'),
    ('pid_controller', 'cmd_vel', 'wheel_command'),
    ('whole tick', 'odom', 'next odom'),
)


class HopProbe:
    """Listen on ``domain_id`` and keep each chain message's (tick stamp, source wall stamp).

    ``start()`` spins a node in a thread of this process; ``stop()`` ends it and returns
    ``{link: [(stamp_ns, source_ns), ...]}`` (``cmd_vel``: ``(None, source_ns)``).
    """

    def __init__(self, domain_id):
        """Prepare a probe on ROS domain ``domain_id`` (localhost discovery, as a run's)."""
        self.domain_id = int(domain_id)
        self.samples = {name: [] for name in ('clock', 'odom', 'desired_velocity', 'cmd_vel',
                                              'wheel_command', 'status')}
        self._thread = None
        self._stop = threading.Event()
        self._ready = threading.Event()

    def _keep(self, name, stamp_of):
        def callback(msg, info):
            self.samples[name].append((stamp_of(msg), info.get('source_timestamp')))
        return callback

    def _subscribe(self, node):
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import Twist, Vector3Stamped
        from nav_msgs.msg import Odometry
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState
        from fuzzy_apf_nav.ros.node_tools import stamp_ns

        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        header = (lambda msg: stamp_ns(msg.header))
        for msg_type, topic, name, stamp_of in (
                (Clock, '/clock', 'clock', lambda msg: msg.clock.sec * 10**9 + msg.clock.nanosec),
                (Odometry, '/odom', 'odom', header),
                (Vector3Stamped, '/apf/desired_velocity', 'desired_velocity', header),
                (Twist, '/cmd_vel', 'cmd_vel', lambda msg: None),
                (JointState, '/wheel_command', 'wheel_command', header),
                (DiagnosticArray, '/sim/status', 'status', header)):
            node.create_subscription(msg_type, topic, self._keep(name, stamp_of), qos)

    def _spin(self):
        import os
        import tempfile
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        from fuzzy_apf_nav.harness.dds_profile import profile_environment

        # The run's discovery profile (``harness.dds_profile``) for this participant too, or it
        # joins the graph seconds after the first tick (Fast DDS reads it once per process).
        os.environ.update(profile_environment(
            dict(os.environ), os.path.join(tempfile.gettempdir(), 'fuzzy_apf_nav_hop_probe')))
        context = rclpy.Context()
        rclpy.init(args=[], context=context, domain_id=self.domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        node = rclpy.create_node('hop_probe', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        try:
            self._subscribe(node)
            self._ready.set()
            while not self._stop.is_set():
                executor.spin_once(timeout_sec=0.05)
        finally:
            executor.shutdown()
            node.destroy_node()
            rclpy.try_shutdown(context=context)

    def start(self):
        """Start listening (returns once the subscriptions exist)."""
        self._thread = threading.Thread(target=self._spin, name='hop_probe', daemon=True)
        self._thread.start()
        self._ready.wait(30.0)

    def stop(self):
        """Stop listening; return the samples."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(10.0)
        return self.samples


def _by_stamp(pairs, after=None):
    """Return ``{stamp: first source time}`` (a tick published again keeps its first send).

    With ``after`` (``{stamp: source}``) only sends at or after ``after[stamp]`` count.
    """
    kept = {}
    for stamp, source in pairs:
        if after is None or (stamp in after and source >= after[stamp]):
            kept.setdefault(stamp, source)
    return kept


def tick_links(samples):
    """Return ``[{link: source_ns}, ...]``, one per tick whose whole chain was seen.

    The links are those of :data:`HOPS`; ``status`` is the first status stamped with the
    tick after its odometry, ``cmd_vel`` the first one sent after the tick's desired velocity.
    """
    chain = ('clock', 'odom', 'desired_velocity', 'wheel_command')
    links = {name: _by_stamp(samples[name]) for name in chain}
    links['status'] = _by_stamp(samples['status'], after=links['odom'])
    commands = np.array(sorted(source for _, source in samples['cmd_vel']), dtype=np.int64)
    stamps = sorted(links['odom'])
    ticks = []
    for stamp, following in zip(stamps, stamps[1:]):
        tick = {name: links[name].get(stamp) for name in links}
        tick['next clock'] = links['clock'].get(following)
        tick['next odom'] = links['odom'][following]
        if tick['desired_velocity'] is not None and len(commands):
            after = np.searchsorted(commands, tick['desired_velocity'])
            tick['cmd_vel'] = int(commands[after]) if after < len(commands) else None
        if all(value is not None for value in tick.values()):
            ticks.append(tick)
    return ticks


def hop_breakdown(samples):
    """Return ``{hop: {'mean_ms', 'p50_ms', 'p99_ms'}}`` over the ticks seen, plus ``ticks``."""
    ticks = tick_links(samples)
    figures = {'ticks': len(ticks)}
    for hop, start, end in HOPS:
        spans = np.array([(tick[end] - tick[start]) * 1e-6 for tick in ticks])
        if len(spans):
            figures[hop] = {'mean_ms': round(float(spans.mean()), 3),
                            'p50_ms': round(float(np.percentile(spans, 50)), 3),
                            'p99_ms': round(float(np.percentile(spans, 99)), 3)}
    return figures


def format_breakdown(figures):
    """Return the breakdown as printable lines (one per hop)."""
    lines = [f"  per-hop wall time over {figures.get('ticks', 0)} ticks (ms):"
             f"{'mean':>10}{'p50':>9}{'p99':>9}"]
    for hop, _, _ in HOPS:
        if hop in figures:
            row = figures[hop]
            lines.append(f"    {hop:<28}{row['mean_ms']:>9.3f}{row['p50_ms']:>9.3f}"
                         f"{row['p99_ms']:>9.3f}")
    return lines
