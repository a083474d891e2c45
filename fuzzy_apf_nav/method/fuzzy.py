"""The fuzzy collision controller of section VII (Fig. 9, Table 3): ranges + setpoint -> cmd_vel.

Inputs (antecedents):

- ``front``, ``left``, ``right``: distance from the robot's rim (m), universe
  ``[0, max_range]``. ``possible`` (collision possible) is z-shaped: 1 below
  ``possible_full``, 0 above ``possible_zero``; ``not_possible`` is its complement.
- ``angle_error``: desired heading minus current heading (rad, wrapped), universe
  ``[-pi, pi]``; ``N`` trapezoid (1 below ``-angle_zero_width``, 0 from 0), ``Z`` triangle
  ``(-w, 0, w)``, ``P`` trapezoid (0 up to 0, 1 above ``w``).
- ``speed_demand``: the APF's desired speed divided by ``max_speed``, universe ``[0, 1]``;
  ``slow`` / ``medium`` / ``fast`` triangles peaking at 0, 0.5, 1. (The paper's
  ``Velocity_Error``; see docs/fuzzy_rules.md for why we feed the demand, not an error.)

Outputs (consequents) ``wr`` and ``wl``: normalised wheel rim speeds, universe ``[-1, 1]``,
terms ``BN SN Z SP BP`` (triangles with peaks -1, -0.5, 0, 0.5, 1), Mamdani inference with
AND = min, max accumulation and centroid defuzzification. The 72 rules are
``fuzzy_apf_nav.method.fuzzy_rules.RULES``.

Mapping to ``cmd_vel`` with ``s = max_wheel_speed`` (m/s of rim speed per unit output) and the
wheel separation ``L`` (the differential drive of docs/architecture.md with the rim speeds
``s wr`` and ``s wl``)::

    v     = s (wr + wl) / 2          clipped to [-max_speed, max_speed]
    omega = s (wr - wl) / L          clipped to [-max_omega, max_omega]
"""

from dataclasses import dataclass
import functools
import math

from fuzzy_apf_nav.method.fuzzy_compiled import CompiledFuzzySystem, reference_evaluate
from fuzzy_apf_nav.method.fuzzy_tables import (angle_corners, fuzzy_tables, OUTPUT_NAMES,
                                               peak_corners, rule_label, SENSORS, SPEED_PEAKS,
                                               universes, WHEEL_PEAKS)
from fuzzy_apf_nav.method.fuzzy_rules import (ANGLE_TERMS, mirror_inputs, MIRROR_INDEX,
                                              NOT_POSSIBLE, POSSIBLE, RULES, SPEED_TERMS,
                                              WHEEL_TERMS)
from fuzzy_apf_nav.basics.kinematics import wrap_angle
from fuzzy_apf_nav.basics.schema import check_settings, setting
from fuzzy_apf_nav.robot.sensors import reading_or_rim

INPUT_NAMES = SENSORS + ('angle_error', 'speed_demand')


@dataclass(frozen=True)
class FuzzyParams:
    """Membership function parameters (distances in m from the rim, angles in rad).

    Frozen (hashable): the compiled system is cached per parameter set (:func:`compiled_system`),
    so a node compiles it once at start and its parameters are read-only. Beyond each field's
    range, the sets need ``possible_full < possible_zero <= max_range`` and
    ``angle_zero_width < pi``.
    """

    max_range: float = setting(3.0, "upper end of the distance universe, the sensors' max range",
                               'm', low=0.1, high=20.0, read_only=True)
    possible_full: float = setting(
        0.25, 'distance from the rim below which a collision is fully possible', 'm',
        low=0.01, high=10.0, read_only=True)
    possible_zero: float = setting(
        0.6, 'distance from the rim above which a collision is not possible', 'm',
        low=0.02, high=20.0, read_only=True)
    angle_zero_width: float = setting(math.pi / 4, 'half width of the angle error term Z', 'rad',
                                      low=0.01, high=3.1, read_only=True)
    distance_step: float = setting(0.01, 'distance universe resolution', 'm',
                                   low=0.001, high=0.25, read_only=True)
    angle_step: float = setting(math.pi / 180, 'angle universe resolution', 'rad',
                                low=0.001, high=0.25, read_only=True)
    speed_step: float = setting(0.01, 'speed-demand universe resolution',
                                low=0.001, high=0.25, read_only=True)
    output_step: float = setting(0.01, 'wheel-output universe resolution',
                                 low=0.001, high=0.25, read_only=True)

    def __post_init__(self):
        """Refuse parameters that do not make valid fuzzy sets, with the reason."""
        check_settings(self)
        if not 0.0 < self.possible_full < self.possible_zero <= self.max_range:
            raise ValueError('need 0 < possible_full < possible_zero <= max_range, got '
                             f'{self.possible_full}, {self.possible_zero}, {self.max_range}')
        if not 0.0 < self.angle_zero_width < math.pi:
            raise ValueError(f'angle_zero_width must lie in (0, pi), got {self.angle_zero_width}')


def build_control_system(params=None):
    """Build the scikit-fuzzy ``ControlSystem`` of the controller from the rule table.

    The reference (``ReferenceController``, the tests): the controller itself compiles its
    system from ``fuzzy_tables``, the same sets built without scikit-fuzzy. scikit-fuzzy (and
    networkx, matplotlib behind it) is imported here, not with the module.
    """
    import networkx as nx
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    params = params or FuzzyParams()
    variables = {}
    distance, angle, speed, wheel = universes(params)
    for name in SENSORS:
        var = ctrl.Antecedent(distance, name)
        possible = fuzz.zmf(distance, params.possible_full, params.possible_zero)
        var[POSSIBLE] = possible
        var[NOT_POSSIBLE] = 1.0 - possible
        variables[name] = var
    var = ctrl.Antecedent(angle, 'angle_error')
    corners = angle_corners(params.angle_zero_width)
    for term in ANGLE_TERMS:
        shape = fuzz.trapmf if len(corners[term]) == 4 else fuzz.trimf
        var[term] = shape(angle, list(corners[term]))
    variables['angle_error'] = var
    var = ctrl.Antecedent(speed, 'speed_demand')
    for term in SPEED_TERMS:
        var[term] = fuzz.trimf(speed, list(peak_corners(SPEED_PEAKS[term], 0.0, 1.0)))
    variables['speed_demand'] = var
    for name in OUTPUT_NAMES:
        var = ctrl.Consequent(wheel, name, defuzzify_method='centroid')
        for term in WHEEL_TERMS:
            var[term] = fuzz.trimf(wheel, list(peak_corners(WHEEL_PEAKS[term], -1.0, 1.0)))
        variables[name] = var
    rules = []
    for index, row in enumerate(RULES):
        antecedent = (variables['front'][row.front] & variables['left'][row.left]
                      & variables['right'][row.right] & variables['angle_error'][row.angle]
                      & variables['speed_demand'][row.speed])
        rules.append(ctrl.Rule(antecedent, (variables['wr'][row.wr], variables['wl'][row.wl]),
                               label=rule_label(index)))
    # Same as ctrl.ControlSystem(rules), whose addrule re-derives the rule order after every
    # rule (quadratic: seconds for 72 rules); the labels are unique by construction.
    system = ctrl.ControlSystem()
    system.graph = nx.compose_all([rule.graph for rule in rules])
    return system


@functools.lru_cache(maxsize=8)
def compiled_system(params):
    """Return the ``CompiledFuzzySystem`` for ``params``, built once per set.

    Built from ``fuzzy_tables`` (numpy only, bit for bit the arrays scikit-fuzzy gives), so a
    process that runs the controller never imports scikit-fuzzy, networkx or matplotlib.
    """
    return CompiledFuzzySystem(*fuzzy_tables(params))


#: ``rule_label(i)`` of every rule, in the order of ``RULES``.
RULE_LABELS = tuple(rule_label(i) for i in range(len(RULES)))


class ReferenceController:
    """The scikit-fuzzy ``ControlSystemSimulation`` of the controller (slow; the reference)."""

    def __init__(self, params=None, control_system=None):
        """Wrap a simulation of ``control_system`` (built from ``params`` if not given)."""
        self.control_system = control_system or build_control_system(params)
        from skfuzzy import control as ctrl

        self.simulation = ctrl.ControlSystemSimulation(self.control_system)

    def evaluate(self, **inputs):
        """Return ``{'wr': ..., 'wl': ...}`` for crisp inputs; nan where no rule fired."""
        outputs = reference_evaluate(self.simulation, inputs)
        return {name: float(outputs.get(name, math.nan)) for name in OUTPUT_NAMES}


def sanitize_range(distance, max_range):
    """Map a REP 117 range reading to the distance universe ``[0, max_range]``.

    ``+inf`` (nothing within range) -> ``max_range``; ``-inf`` (closer than the minimum range:
    collision imminent) -> 0; NaN (invalid reading: unknown is unsafe) -> 0
    (``robot.sensors.reading_or_rim``); others clipped.
    """
    return min(max(reading_or_rim(distance), 0.0), max_range)


class FuzzyCollisionController:
    """The controller: fuzzy wheel speeds from ranges and the APF setpoint, mapped to cmd_vel."""

    def __init__(self, params=None, max_wheel_speed=1.2, max_speed=1.0, wheel_separation=0.3,
                 max_omega=None):
        """Set up the fuzzy system and the output mapping.

        ``max_wheel_speed`` is the rim speed (m/s) of one unit of fuzzy output; ``max_omega``
        defaults to the largest turn rate the outputs can ask, ``2 max_wheel_speed / L``.
        """
        self.params = params or FuzzyParams()
        if max_wheel_speed <= 0.0 or max_speed <= 0.0 or wheel_separation <= 0.0:
            raise ValueError('max_wheel_speed, max_speed and wheel_separation must be > 0')
        self.max_wheel_speed = float(max_wheel_speed)
        self.max_speed = float(max_speed)
        self.wheel_separation = float(wheel_separation)
        self.max_omega = (2.0 * self.max_wheel_speed / self.wheel_separation
                          if max_omega is None else float(max_omega))
        self.system = compiled_system(self.params)

    def _inputs(self, front, left, right, angle_error, speed_demand):
        """Return the crisp inputs the rules see, and whether they are mirrored.

        Sanitised: REP 117 ranges, wrapped angle, clipped demand; a NaN angle error or speed
        demand is treated as 0 (no turn, stop). Mirrored (sides swapped, angle negated) when
        the left reading is the larger, so that the right side, where the tie rows turn, is
        the freer one; the caller then swaps ``wr`` and ``wl`` back.
        """
        max_range = self.params.max_range
        angle_error = float(angle_error)
        speed_demand = float(speed_demand)
        values = (sanitize_range(front, max_range), sanitize_range(left, max_range),
                  sanitize_range(right, max_range),
                  0.0 if math.isnan(angle_error) else wrap_angle(angle_error),
                  0.0 if math.isnan(speed_demand) else min(max(speed_demand, 0.0), 1.0))
        mirrored = values[1] > values[2]
        if mirrored:
            values = mirror_inputs(*values)
        return dict(zip(INPUT_NAMES, values)), mirrored

    def wheel_outputs(self, front, left, right, angle_error, speed_demand):
        """Return the normalised wheel speeds ``(wr, wl)`` in [-1, 1]."""
        inputs, mirrored = self._inputs(front, left, right, angle_error, speed_demand)
        outputs = self.system.evaluate(**inputs)
        wr, wl = outputs['wr'], outputs['wl']
        return (wl, wr) if mirrored else (wr, wl)

    def command(self, ranges, angle_error, speed_demand):
        """Return ``(v, omega, info)`` for ranges ``{front, left, right}`` (m, REP 117).

        ``info`` holds ``wr``, ``wl``, ``collision_possibility`` (the largest ``possible``
        degree over the three sensors), ``strongest_rule`` (index into ``RULES``, the rule of
        the real inputs), its ``firing`` strength and ``mirrored`` (whether the rules saw the
        mirror image, :meth:`_inputs`).
        """
        inputs, mirrored = self._inputs(ranges['front'], ranges['left'], ranges['right'],
                                        angle_error, speed_demand)
        explanation = self.system.explain(**inputs)
        wr, wl = explanation.outputs['wr'], explanation.outputs['wl']
        if mirrored:
            wr, wl = wl, wr
        s = self.max_wheel_speed
        v = min(max(s * (wr + wl) / 2.0, -self.max_speed), self.max_speed)
        omega = min(max(s * (wr - wl) / self.wheel_separation, -self.max_omega), self.max_omega)
        firing = explanation.firing
        strengths = [firing[label] for label in RULE_LABELS]
        strongest = strengths.index(max(strengths))     # the first of the strongest
        possibility = max(explanation.memberships[(name, POSSIBLE)] for name in SENSORS)
        info = {'wr': wr, 'wl': wl, 'collision_possibility': possibility,
                'strongest_rule': MIRROR_INDEX[strongest] if mirrored else strongest,
                'firing': firing[RULE_LABELS[strongest]], 'mirrored': mirrored}
        return v, omega, info
