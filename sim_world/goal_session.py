"""Goal after goal on one simulation: each goal's outcome, time and path (the session's referee).

A :class:`GoalSession` wraps a :class:`sim_world.simulation.Simulation` and keeps one record
per goal. Contract:

- :meth:`GoalSession.start` makes a new goal the simulation's (its time limit, the world's
  ``time_limit``, counts from now); a goal still under way ends ``preempted``.
- :meth:`GoalSession.cancel` ends the goal under way ``cancelled``; the robot is left idle.
- :meth:`GoalSession.after_step` is called after every ``Simulation.step``: a goal whose
  outcome the simulation decided (``reached``, ``collided``, ``timeout``) is recorded, and,
  with ``keep_going`` (a session), the simulation is set idle to wait for the next goal.
  Without it (a one-goal run) the simulation stays ended, as ``fuzzy-apf-nav run`` wants.

A record (:meth:`GoalSession.records`, finished goals first, then the one under way with
outcome ``running``) holds ``goal`` (1, 2, ...), ``x``, ``y``, ``tolerance``, ``outcome``,
``started_s`` and ``ended_s`` (simulated seconds; ``ended_s`` None while running), ``time_s``
(from the goal's arrival to its end, or to now), ``path_m`` (distance driven meanwhile) and
``collisions`` (contact episodes meanwhile).
"""

from dataclasses import dataclass

from sim_world.simulation import RUNNING

CANCELLED = 'cancelled'
PREEMPTED = 'preempted'


@dataclass(frozen=True)
class SessionGoal:
    """A goal of a session: position (m, odom) and the distance counted as reached (m)."""

    x: float
    y: float
    tolerance: float


class GoalSession:
    """The goals given to one simulation, in order, with their outcomes."""

    def __init__(self, sim, keep_going=True):
        """Referee ``sim``; a goal it starts with (a one-goal run) is goal 1."""
        self.sim = sim
        self.keep_going = keep_going
        self._finished = []
        self._current = None
        if sim.outcome == RUNNING and sim.goal is not None:
            self._current = self._open(sim.goal)

    def _open(self, goal):
        return {'goal': len(self._finished) + 1, 'x': float(goal.x), 'y': float(goal.y),
                'tolerance': float(goal.tolerance), 'started_s': self.sim.time,
                'start_path': self.sim.robot.distance_travelled,
                'start_collisions': self.sim.collisions}

    def _close(self, outcome):
        record = self._record(self._current, outcome, self.sim.time)
        self._finished.append(record)
        self._current = None
        return record

    def _record(self, opened, outcome, ended):
        sim = self.sim
        return {'goal': opened['goal'], 'x': opened['x'], 'y': opened['y'],
                'tolerance': opened['tolerance'], 'outcome': outcome,
                'started_s': round(opened['started_s'], 6),
                'ended_s': None if outcome == RUNNING else round(ended, 6),
                'time_s': round(sim.time - opened['started_s'], 6),
                'path_m': round(sim.robot.distance_travelled - opened['start_path'], 6),
                'collisions': sim.collisions - opened['start_collisions']}

    @property
    def current(self):
        """Return the record of the goal under way, or None."""
        return None if self._current is None else self._record(self._current, RUNNING, None)

    def start(self, goal):
        """Make ``goal`` (x, y, tolerance) the goal; return the preempted record or None."""
        preempted = self._close(PREEMPTED) if self._current is not None else None
        self._current = self._open(goal)
        self.sim.set_goal(goal)
        self.after_step()          # a goal reached where the robot stands ends at once
        return preempted

    def cancel(self):
        """End the goal under way as cancelled, leaving the robot idle; return its record."""
        if self._current is None:
            return None
        record = self._close(CANCELLED)
        self.sim.clear_goal()
        return record

    def after_step(self):
        """Record the goal the simulation ended; return its record (None if none ended)."""
        if self._current is None or self.sim.outcome == RUNNING:
            return None
        record = self._close(self.sim.outcome)
        if self.keep_going:
            self.sim.clear_goal()
        return record

    def records(self):
        """Return every goal's record: the finished ones, then the one under way."""
        current = self.current
        return list(self._finished) + ([current] if current else [])
