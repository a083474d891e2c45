"""Tests of the fuzzy collision controller: rule table, scikit-fuzzy system, compiled evaluator."""

import math
from pathlib import Path

import numpy as np
import pytest
import skfuzzy as fuzz
from skfuzzy import control as ctrl

from fuzzy_apf_nav.method.fuzzy import (build_control_system, FuzzyCollisionController,
                                        FuzzyParams, ReferenceController, rule_label)
from fuzzy_apf_nav.method.fuzzy_compiled import (CompiledFuzzySystem, max_difference,
                                                 random_inputs, reference_batch)
from fuzzy_apf_nav.method.fuzzy_rules import (ANGLE_TERMS, DISTANCE_TERMS, mirror_rule,
                                              PAPER_DEVIATIONS, PAPER_TABLE_3, paper_rows_cited,
                                              RULES, rules_markdown, SPEED_TERMS, TIE_BREAK_ROWS,
                                              WHEEL_TERMS)

# scikit-fuzzy 0.5.0 calls np.maximum with a positional output array (deprecated in numpy 2).
pytestmark = pytest.mark.filterwarnings('ignore:Passing more than 2 positional arguments')

DOCS = Path(__file__).resolve().parents[1] / 'docs' / 'fuzzy_rules.md'
TOLERANCE = 1e-9


@pytest.fixture(scope='module')
def system():
    """Build the default scikit-fuzzy control system."""
    return build_control_system(FuzzyParams())


@pytest.fixture(scope='module')
def compiled(system):
    """Compile the default system."""
    return CompiledFuzzySystem.from_control_system(system)


@pytest.fixture(scope='module')
def controller():
    """Make a controller with default parameters."""
    return FuzzyCollisionController()


def _key(rule):
    return rule.front, rule.left, rule.right, rule.angle, rule.speed


# --- the rule table ---------------------------------------------------------------------------

def test_table_covers_all_72_combinations_once():
    """Every front x left x right x angle x speed combination has exactly one rule."""
    keys = [_key(rule) for rule in RULES]
    assert len(RULES) == 72 and len(set(keys)) == 72
    assert set(keys) == {(f, left, right, a, s) for f in DISTANCE_TERMS
                         for left in DISTANCE_TERMS for right in DISTANCE_TERMS
                         for a in ANGLE_TERMS for s in SPEED_TERMS}
    for rule in RULES:
        assert rule.wr in WHEEL_TERMS and rule.wl in WHEEL_TERMS
        assert rule.source == 'derived' or rule.source.startswith('Table 3 #')
        assert rule.note


def test_table_is_mirror_symmetric_except_the_tie_breaks():
    """Mirroring (left<->right, N<->P, Wr<->Wl) maps the table onto itself but for 6 ties."""
    by_key = {_key(rule): rule for rule in RULES}
    for index, rule in enumerate(RULES):
        mirrored = mirror_rule(rule)
        partner = by_key[_key(mirrored)]
        if index in TIE_BREAK_ROWS:
            assert partner is rule and rule.wr != rule.wl
        else:
            assert (partner.wr, partner.wl) == (mirrored.wr, mirrored.wl), rule
    ties = [RULES[i] for i in TIE_BREAK_ROWS]
    assert len(ties) == 6 and all(rule.front == 'possible' and rule.angle == 'Z'
                                  for rule in ties)
    # All turn right (Wr < Wl), boxed in as Table 3 #4; the controller makes right the freer.
    for rule in ties:
        order = WHEEL_TERMS.index
        assert order(rule.wr) < order(rule.wl)
        if rule.left == 'possible':
            assert (rule.wr, rule.wl) == ('BN', 'BP')


def test_cited_table_3_rows_are_as_the_paper_prints_them():
    """Rows citing Table 3 #k have the paper's inputs and outputs; the rest are deviations."""
    cited = set()
    for rule in RULES:
        for number in paper_rows_cited(rule):
            assert PAPER_TABLE_3[number] == _key(rule) + (rule.wr, rule.wl), number
            cited.add(number)
    assert cited | set(PAPER_DEVIATIONS) == set(PAPER_TABLE_3)
    assert not cited & set(PAPER_DEVIATIONS)
    by_key = {_key(rule): rule for rule in RULES}
    for number in PAPER_DEVIATIONS:
        paper = PAPER_TABLE_3[number]
        ours = by_key[paper[:5]]
        assert (ours.wr, ours.wl) != paper[5:]
        assert f'#{number}' in ours.note


def test_docs_hold_the_generated_table():
    """docs/fuzzy_rules.md contains the current output of rules_markdown()."""
    table = rules_markdown()
    assert len(table.strip().splitlines()) == 74
    assert table in DOCS.read_text()


# --- membership functions ---------------------------------------------------------------------

def test_membership_functions_partition_unity_and_hit_their_vertices(system):
    """Each input's terms sum to 1 on the grid, so some rule always fires; vertices exact."""
    variables = {var.label: var for var in system.antecedents}
    for var in variables.values():
        total = sum(term.mf for term in var.terms.values())
        assert np.allclose(total, 1.0, atol=1e-12), var.label
    front = variables['front']

    def degree(var, term, value):
        return float(np.interp(value, var.universe, var[term].mf))

    full, zero = FuzzyParams().possible_full, FuzzyParams().possible_zero
    assert degree(front, 'possible', full) == pytest.approx(1.0)
    assert degree(front, 'possible', 0.5 * (full + zero)) == pytest.approx(0.5)
    assert degree(front, 'possible', zero) == pytest.approx(0.0)
    angle = variables['angle_error']
    assert degree(angle, 'N', -math.pi / 4) == pytest.approx(1.0, abs=1e-9)
    assert degree(angle, 'Z', -math.pi / 8) == pytest.approx(0.5, abs=1e-9)
    assert degree(angle, 'P', math.pi / 2) == pytest.approx(1.0)
    speed = variables['speed_demand']
    assert degree(speed, 'medium', 0.25) == pytest.approx(0.5)


def test_some_rule_always_fires_at_least_half(compiled):
    """With partitions of unity the best rule fires at >= 1/2 (never an empty aggregate)."""
    inputs = random_inputs(compiled, 300, np.random.default_rng(2))
    for i in range(300):
        sample = {name: float(values[i]) for name, values in inputs.items()}
        assert max(compiled.explain(**sample).firing.values()) >= 0.5 - 1e-12


def test_params_are_validated():
    """Impossible fuzzy-set parameters are refused with a reason."""
    with pytest.raises(ValueError, match='possible_full'):
        FuzzyParams(possible_full=1.2, possible_zero=1.0)
    with pytest.raises(ValueError, match='angle_zero_width'):
        FuzzyParams(angle_zero_width=4.0)


# --- the compiled evaluator against scikit-fuzzy ----------------------------------------------

def test_compiled_matches_scikit_fuzzy_on_random_and_edge_inputs(system, compiled):
    """2000 random and vertex/bound/inf inputs: compiled batch == skfuzzy (array mode)."""
    inputs = random_inputs(compiled, 2000, np.random.default_rng(7))
    expected = reference_batch(system, inputs)
    got = compiled.evaluate_batch(inputs)
    assert max_difference(expected, got) < TOLERANCE


def test_compiled_matches_scikit_fuzzy_on_the_vertex_grid(system, compiled):
    """Every input at an exact vertex (cross product of a vertex subset) matches skfuzzy."""
    rng = np.random.default_rng(3)
    grids = [compiled.input_vertices[name] for name in compiled.input_names]
    mesh = np.meshgrid(*[rng.choice(grid, min(3, grid.size), replace=False) for grid in grids])
    inputs = {name: axis.ravel() for name, axis in zip(compiled.input_names, mesh)}
    assert max_difference(reference_batch(system, inputs), compiled.evaluate_batch(inputs)) \
        < TOLERANCE


def test_single_evaluate_matches_compute(system, compiled):
    """evaluate() equals one ControlSystemSimulation.compute() per input, and the batch."""
    reference = ReferenceController(control_system=system)
    inputs = random_inputs(compiled, 3, np.random.default_rng(11))
    batch = compiled.evaluate_batch(inputs)
    for i in range(3):
        sample = {name: float(values[i]) for name, values in inputs.items()}
        want = reference.evaluate(**sample)
        got = compiled.evaluate(**sample)
        for name in ('wr', 'wl'):
            assert got[name] == pytest.approx(want[name], abs=TOLERANCE)
            assert got[name] == pytest.approx(batch[name][i], abs=TOLERANCE)


def test_outputs_stay_in_the_universe(compiled):
    """Centroids lie in [-1, 1], in fact within the extreme term centroids (+-5/6)."""
    out = compiled.evaluate_batch(random_inputs(compiled, 4000, np.random.default_rng(5)))
    for values in out.values():
        assert np.all(np.isfinite(values))
        assert np.all(np.abs(values) <= 5.0 / 6.0 + 1e-12)


def test_hand_computed_centroids(compiled):
    """Clear surroundings, on heading: one or two rules fire; centroids in closed form."""
    clear = dict(front=3.0, left=3.0, right=3.0, angle_error=0.0)
    # Fast only: (BP, BP) at strength 1, the centroid of triangle (0.5, 1, 1) is 5/6.
    out = compiled.evaluate(speed_demand=1.0, **clear)
    assert out['wr'] == pytest.approx(5.0 / 6.0, abs=1e-12)
    # Medium only: (SP, SP), centroid 1/2.
    assert compiled.evaluate(speed_demand=0.5, **clear)['wl'] == pytest.approx(0.5, abs=1e-12)
    # Medium and fast at 1/2: a ramp 0 -> 1/2 on [0, 1/4], then flat 1/2 up to 1:
    # area 1/16 + 3/8 = 7/16, moment 1/96 + 15/64, centroid 47/84.
    out = compiled.evaluate(speed_demand=0.75, **clear)
    assert out['wr'] == pytest.approx(47.0 / 84.0, abs=1e-12)
    assert out['wl'] == pytest.approx(47.0 / 84.0, abs=1e-12)


def test_no_firing_rule_gives_nan_like_skfuzzy_leaves_it_out():
    """With a sparse rule base no rule may fire: skfuzzy drops the output, we return nan."""
    universe = np.linspace(0.0, 1.0, 11)
    x = ctrl.Antecedent(universe, 'x')
    x['low'] = fuzz.trimf(universe, [0.0, 0.0, 0.5])
    x['high'] = fuzz.trimf(universe, [0.5, 1.0, 1.0])
    y = ctrl.Consequent(universe, 'y')
    y['a'] = fuzz.trimf(universe, [0.0, 0.3, 0.6])
    y['b'] = fuzz.trimf(universe, [0.4, 0.7, 1.0])
    system = ctrl.ControlSystem([ctrl.Rule(x['low'], y['a'], label='only')])
    compiled = CompiledFuzzySystem.from_control_system(system)
    simulation = ctrl.ControlSystemSimulation(system)
    simulation.input['x'] = 0.8
    simulation.compute()
    assert 'y' not in simulation.output
    assert math.isnan(compiled.evaluate(x=0.8)['y'])
    simulation.input['x'] = 0.2
    simulation.compute()
    assert compiled.evaluate(x=0.2)['y'] == pytest.approx(simulation.output['y'], abs=1e-12)


def test_compile_refuses_what_it_cannot_reproduce():
    """Non-unimodal output terms and NaN inputs are refused."""
    universe = np.linspace(0.0, 1.0, 11)
    x = ctrl.Antecedent(universe, 'x')
    x['all'] = np.ones(11)
    y = ctrl.Consequent(universe, 'y')
    y['twin'] = np.abs(np.sin(2.0 * np.pi * universe))
    system = ctrl.ControlSystem([ctrl.Rule(x['all'], y['twin'], label='r')])
    with pytest.raises(ValueError, match='unimodal'):
        CompiledFuzzySystem.from_control_system(system)
    y2 = ctrl.Consequent(universe, 'y2')
    y2['one'] = fuzz.trimf(universe, [0.0, 0.5, 1.0])
    good = CompiledFuzzySystem.from_control_system(
        ctrl.ControlSystem([ctrl.Rule(x['all'], y2['one'], label='r')]))
    assert good.evaluate(x=0.3)['y2'] == pytest.approx(0.5)
    with pytest.raises(ValueError, match='NaN'):
        good.evaluate(x=math.nan)


# --- the controller ---------------------------------------------------------------------------

def test_free_and_on_heading_drives_both_wheels_forward_fast(controller):
    """Nothing in range, angle 0, speed 1: straight ahead at full speed."""
    wr, wl = controller.wheel_outputs(math.inf, math.inf, math.inf, 0.0, 1.0)
    assert wr == pytest.approx(wl) and wr > 0.8
    v, omega, info = controller.command(
        {'front': math.inf, 'left': math.inf, 'right': math.inf}, 0.0, 1.0)
    assert v == pytest.approx(1.0) and omega == pytest.approx(0.0, abs=1e-12)
    assert info['collision_possibility'] == 0.0
    strongest = RULES[info['strongest_rule']]
    assert _key(strongest) == ('not_possible',) * 3 + ('Z', 'fast')
    assert info['firing'] == pytest.approx(1.0)


def test_a_tie_turns_toward_the_freer_side(controller):
    """Front close, setpoint straight ahead: the robot turns to the side with more room.

    Left at 0.42 m (half ``possible``): "front only: tie" and "front and left: turn right"
    fire about equally. With the ties turning left by convention (the old table) the two
    cancelled (omega about 0, the robot stood still); now both turn right.
    """
    _, omega, info = controller.command({'front': 0.22, 'left': 0.42, 'right': 1.45}, 0.0, 0.41)
    assert omega < -2.0 and info['mirrored'] is False
    _, omega, info = controller.command({'front': 0.22, 'left': 1.45, 'right': 0.42}, 0.0, 0.41)
    assert omega > 2.0 and info['mirrored'] is True
    wr, wl = controller.wheel_outputs(0.22, 1.45, 0.42, 0.0, 0.41)     # mirrored there too
    assert wr == pytest.approx(info['wr']) and wl == pytest.approx(info['wl']) and wr > wl
    _, omega, _ = controller.command({'front': 0.2, 'left': 3.0, 'right': 3.0}, 0.0, 0.8)
    _, omega_boxed, _ = controller.command({'front': 0.2, 'left': 0.2, 'right': 0.2}, 0.0, 0.1)
    assert omega < -2.0 and omega_boxed < -2.0      # both alike: right, as Table 3 #4


def test_mirroring_the_inputs_mirrors_the_command_and_names_the_real_rule(controller):
    """Off the ties, swapping the sides and the angle's sign negates omega and keeps v."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        front, left, right = rng.uniform(0.0, 1.0, 3)
        if abs(left - right) < 1e-6:
            continue
        error, demand = rng.uniform(-math.pi, math.pi), rng.uniform(0.0, 1.0)
        v, omega, info = controller.command({'front': front, 'left': left, 'right': right},
                                            error, demand)
        v_m, omega_m, info_m = controller.command(
            {'front': front, 'left': right, 'right': left}, -error, demand)
        assert info['mirrored'] != info_m['mirrored']
        assert v_m == pytest.approx(v, abs=1e-9) and omega_m == pytest.approx(-omega, abs=1e-9)
    # The strongest rule is the one of the real inputs: left close, right clear.
    _, _, info = controller.command({'front': 3.0, 'left': 0.1, 'right': 3.0}, 0.0, 0.5)
    assert info['mirrored'] is False
    _, _, info = controller.command({'front': 3.0, 'left': 3.0, 'right': 0.1}, 0.0, 0.5)
    assert info['mirrored'] is True
    rule = RULES[info['strongest_rule']]
    assert (rule.left, rule.right) == ('not_possible', 'possible')


def test_obstacle_ahead_makes_it_turn(controller):
    """An obstacle close ahead with the goal straight on: slow down and turn."""
    v, omega, info = controller.command({'front': 0.2, 'left': 3.0, 'right': 3.0}, 0.0, 0.8)
    assert abs(omega) > 2.0 and abs(v) < 0.3
    assert info['collision_possibility'] == pytest.approx(1.0)
    # Blocked ahead and on one side: turn away from that side.
    _, omega_left, _ = controller.command({'front': 0.2, 'left': 0.2, 'right': 3.0}, 0.0, 0.8)
    _, omega_right, _ = controller.command({'front': 0.2, 'left': 3.0, 'right': 0.2}, 0.0, 0.8)
    assert omega_left < -1.0 and omega_right > 1.0
    # Only the left side close, goal straight on: veer right while moving on.
    v, omega, _ = controller.command({'front': 3.0, 'left': 0.2, 'right': 3.0}, 0.0, 0.5)
    assert omega < 0.0 and v > 0.3


def test_goal_to_the_left_turns_left_when_free(controller):
    """A positive angle error (goal counter-clockwise) gives a positive turn rate."""
    _, omega, _ = controller.command({'front': 3.0, 'left': 3.0, 'right': 3.0}, 1.5, 0.5)
    assert omega > 0.0


def test_command_maps_wheels_to_cmd_vel(controller):
    """Map wheels by v = s (wr + wl) / 2, omega = s (wr - wl) / L (s = 1.2 m/s, L = 0.3 m)."""
    v, omega, info = controller.command({'front': 0.6, 'left': 1.5, 'right': 0.8}, -0.4, 0.3)
    assert v == pytest.approx(1.2 * (info['wr'] + info['wl']) / 2.0)
    assert omega == pytest.approx(1.2 * (info['wr'] - info['wl']) / 0.3)
    limited = FuzzyCollisionController(max_speed=0.5, max_omega=1.0)
    v, omega, _ = limited.command({'front': 3.0, 'left': 3.0, 'right': 3.0}, 0.0, 1.0)
    assert v == pytest.approx(0.5)
    _, omega, _ = limited.command({'front': 0.1, 'left': 3.0, 'right': 3.0}, 0.0, 1.0)
    assert abs(omega) == pytest.approx(1.0)


def test_range_readings_follow_rep_117(controller):
    """+inf is max range, -inf is 0 (too close), NaN is 0 (unknown = unsafe); wrap angles."""
    def run(front, angle=0.3):
        return controller.command({'front': front, 'left': 2.0, 'right': 2.5}, angle, 0.7)[:2]

    assert run(math.inf) == run(3.0) == run(7.5)
    assert run(-math.inf) == run(0.0) == run(math.nan) == run(-0.5)
    assert run(0.5, 0.3 + 2.0 * math.pi) == pytest.approx(run(0.5, 0.3))
    assert controller.wheel_outputs(1.0, 1.0, 1.0, math.nan, math.nan) == \
        controller.wheel_outputs(1.0, 1.0, 1.0, 0.0, 0.0)


def test_rule_labels_follow_the_table(system, compiled):
    """The control system's rules carry the table's order in their labels."""
    assert set(compiled.rule_labels) == {rule_label(i) for i in range(len(RULES))}
    firing = compiled.explain(front=3.0, left=3.0, right=3.0, angle_error=-2.0,
                              speed_demand=1.0).firing
    strongest = max(firing, key=firing.get)
    rule = RULES[int(strongest.split('_')[1])]
    assert _key(rule) == ('not_possible',) * 3 + ('N', 'fast')
    assert (rule.wr, rule.wl) == ('SN', 'SP')


@pytest.mark.parametrize('params', [FuzzyParams(), FuzzyParams(
    possible_full=0.3, possible_zero=0.9, angle_zero_width=0.5, distance_step=0.013,
    angle_step=0.02, speed_step=0.03, output_step=0.007)])
def test_the_sets_built_without_scikit_fuzzy_are_its_own_bit_for_bit(params):
    """``fuzzy_tables`` gives scikit-fuzzy's universes, membership arrays and rules exactly."""
    from fuzzy_apf_nav.method.fuzzy import OUTPUT_NAMES
    from fuzzy_apf_nav.method.fuzzy_tables import fuzzy_tables

    reference = build_control_system(params)
    inputs, rules, outputs = fuzzy_tables(params)
    for variables, built in ((reference.antecedents, inputs), (reference.consequents, outputs)):
        variables = {variable.label: variable for variable in variables}
        assert sorted(variables) == sorted(name for name, _, _ in built)
        for name, universe, terms in built:
            assert np.array_equal(universe, variables[name].universe), name
            assert sorted(terms) == sorted(variables[name].terms), name
            for term, membership in terms.items():
                assert np.array_equal(membership, variables[name].terms[term].mf), (name, term)
    read = CompiledFuzzySystem.from_control_system(reference)
    built = CompiledFuzzySystem(inputs, rules, outputs)
    assert built.input_names == read.input_names and built.rule_labels == read.rule_labels
    values = random_inputs(read, 400, np.random.default_rng(7))
    for k in range(400):
        row = {name: float(column[k]) for name, column in values.items()}
        ours, theirs = built.evaluate(**row), read.evaluate(**row)
        assert np.array_equal([ours[n] for n in OUTPUT_NAMES], [theirs[n] for n in OUTPUT_NAMES],
                              equal_nan=True), row


def test_the_fuzzy_controller_node_loads_no_scikit_fuzzy():
    """Starting the fuzzy controller imports neither scikit-fuzzy nor matplotlib nor networkx."""
    import os
    import subprocess
    import sys
    code = ('import sys, rclpy\n'
            'from fuzzy_apf_nav.nodes.fuzzy_controller import FuzzyController\n'
            'rclpy.init(args=[])\n'
            'FuzzyController().destroy_node()\n'
            "print(sorted(m for m in ('skfuzzy', 'matplotlib', 'networkx') if m in sys.modules))")
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=120, env={**os.environ, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'OFF'})
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == '[]', done.stdout
