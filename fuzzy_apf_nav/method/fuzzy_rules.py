"""The rule base of the fuzzy collision controller (section VII, Table 3 of the paper), as data.

Every combination of the five inputs has exactly one rule: 2 (front) x 2 (left) x 2 (right)
x 3 (angle error) x 3 (speed demand) = 72 rows. Each row is a ``Rule`` tuple::

    (front, left, right, angle, speed, wr, wl, source, note)

Terms: distances ``possible`` / ``not_possible`` (collision possibility), angle error ``N`` /
``Z`` / ``P`` (desired heading minus current heading; positive = the desired heading is to the
left), speed demand ``slow`` / ``medium`` / ``fast``, wheel outputs ``BN`` ``SN`` ``Z`` ``SP``
``BP``. ``source`` is ``"Table 3 #k"`` (the paper's row, possibly several) or ``"derived"``.

Turning convention (differential drive, yaw counter-clockwise positive): ``Wr > Wl`` turns left,
``Wr < Wl`` turns right, ``Wr = -Wl`` spins in place.
"""

from collections import namedtuple
import itertools

Rule = namedtuple('Rule', 'front left right angle speed wr wl source note')

POSSIBLE = 'possible'
NOT_POSSIBLE = 'not_possible'
DISTANCE_TERMS = (NOT_POSSIBLE, POSSIBLE)
ANGLE_TERMS = ('N', 'Z', 'P')
SPEED_TERMS = ('slow', 'medium', 'fast')
WHEEL_TERMS = ('BN', 'SN', 'Z', 'SP', 'BP')

#: Table 3 of the paper as printed: number -> (front, left, right, angle, speed, Wr, Wl).
PAPER_TABLE_3 = {
    1: (NOT_POSSIBLE, NOT_POSSIBLE, NOT_POSSIBLE, 'N', 'fast', 'SN', 'SP'),
    2: (POSSIBLE, NOT_POSSIBLE, NOT_POSSIBLE, 'P', 'slow', 'SP', 'Z'),
    3: (POSSIBLE, POSSIBLE, NOT_POSSIBLE, 'Z', 'slow', 'Z', 'SP'),
    4: (POSSIBLE, POSSIBLE, POSSIBLE, 'Z', 'slow', 'BN', 'BP'),
    5: (POSSIBLE, NOT_POSSIBLE, NOT_POSSIBLE, 'N', 'fast', 'SN', 'SP'),
    6: (POSSIBLE, NOT_POSSIBLE, POSSIBLE, 'N', 'fast', 'SP', 'SN'),
    7: (POSSIBLE, POSSIBLE, NOT_POSSIBLE, 'N', 'fast', 'SN', 'SP'),
    8: (POSSIBLE, NOT_POSSIBLE, POSSIBLE, 'N', 'fast', 'SP', 'SN'),
    9: (POSSIBLE, POSSIBLE, NOT_POSSIBLE, 'N', 'fast', 'SN', 'SP'),
    10: (NOT_POSSIBLE, NOT_POSSIBLE, POSSIBLE, 'P', 'fast', 'Z', 'SN'),
    11: (NOT_POSSIBLE, NOT_POSSIBLE, POSSIBLE, 'Z', 'fast', 'Z', 'SN'),
    12: (NOT_POSSIBLE, POSSIBLE, NOT_POSSIBLE, 'Z', 'fast', 'SN', 'Z'),
    13: (POSSIBLE, NOT_POSSIBLE, NOT_POSSIBLE, 'P', 'fast', 'SP', 'SN'),
    14: (NOT_POSSIBLE, POSSIBLE, NOT_POSSIBLE, 'Z', 'medium', 'SP', 'BP'),
    15: (NOT_POSSIBLE, POSSIBLE, POSSIBLE, 'Z', 'medium', 'SN', 'BP'),
}

#: Table 3 rows we do not follow, with the reason (docs/fuzzy_rules.md has the discussion).
PAPER_DEVIATIONS = {
    10: 'only the right side is blocked and the goal is to the left, yet the paper backs up '
        '(Wr = Z, Wl = SN gives v < 0) although the front is clear; we turn left in place '
        '(SP, SN), which moves away from the obstacle without driving blind backwards',
    11: 'only the right side is blocked and the heading is right, yet the paper reverses '
        '(Z, SN) with the front clear; we keep going and veer left (BP, SP), the mirror of '
        'row 14',
    12: 'only the left side is blocked and the heading is right, yet the paper reverses '
        '(SN, Z) with the front clear; we keep going and veer right (SP, BP), as row 14 does '
        'for the same situation at medium speed',
    15: 'left and right blocked, front clear (a corridor): the paper spins right (SN, BP) '
        'into the right-hand wall; we drive straight on (SP, SP) down the corridor',
}

#: Mirror images used by the symmetry check: left <-> right, N <-> P, Wr <-> Wl.
ANGLE_MIRROR = {'N': 'P', 'Z': 'Z', 'P': 'N'}


def _free(angle, speed):
    """Return the decision with no collision possible on any side."""
    if angle == 'N':
        return ('SN', 'SP', 'Table 3 #1' if speed == 'fast' else 'derived',
                'free: goal to the right, turn right in place (as #1 at every speed)')
    if angle == 'P':
        return 'SP', 'SN', 'derived', 'free: goal to the left, turn left (mirror of #1)'
    ahead = {'slow': 'Z', 'medium': 'SP', 'fast': 'BP'}[speed]
    return ahead, ahead, 'derived', 'free and on heading: both wheels at the demanded speed'


def _left_only(angle, speed):
    """Return the decision with only the left side blocked."""
    if angle == 'N':
        return ('SN', 'SP', 'derived',
                'left blocked, goal to the right: turn right, away from the obstacle')
    if angle == 'P':
        return ('SP', 'SP', 'derived',
                'left blocked, goal to the left: follow along instead of turning into it')
    if speed == 'slow':
        return 'Z', 'SP', 'derived', 'left blocked, on heading: veer right slowly'
    if speed == 'medium':
        return 'SP', 'BP', 'Table 3 #14', 'left blocked, on heading: veer right'
    return ('SP', 'BP', 'derived',
            'left blocked, on heading: veer right (replaces #12, which reverses)')


def _right_only(angle, speed):
    """Return the decision with only the right side blocked."""
    if angle == 'P':
        note = 'right blocked, goal to the left: turn left in place (mirror of row N)'
        if speed == 'fast':
            note += ' (replaces #10, which reverses)'
        return 'SP', 'SN', 'derived', note
    if angle == 'N':
        return ('SP', 'SP', 'derived',
                'right blocked, goal to the right: follow along instead of turning into it')
    if speed == 'slow':
        return 'SP', 'Z', 'derived', 'right blocked, on heading: veer left slowly'
    if speed == 'medium':
        return 'BP', 'SP', 'derived', 'right blocked, on heading: veer left (mirror of #14)'
    return ('BP', 'SP', 'derived',
            'right blocked, on heading: veer left (replaces #11, which reverses)')


def _corridor(angle, speed):
    """Return the decision with both sides blocked and the front clear."""
    source = 'derived'
    note = 'corridor (both sides blocked, front clear): drive straight on'
    if angle == 'Z' and speed == 'medium':
        note += ' (replaces #15, which spins into the right wall)'
    return 'SP', 'SP', source, note


def _front_only(angle, speed):
    """Return the decision with only the front blocked."""
    slow = speed == 'slow'
    if angle == 'P':
        if slow:
            return 'SP', 'Z', 'Table 3 #2', 'front blocked, goal to the left: pivot left'
        return ('SP', 'SN', 'Table 3 #13' if speed == 'fast' else 'derived',
                'front blocked, goal to the left: spin left')
    if angle == 'N':
        if slow:
            return 'Z', 'SP', 'derived', 'front blocked, goal to the right: pivot right'
        return ('SN', 'SP', 'Table 3 #5' if speed == 'fast' else 'derived',
                'front blocked, goal to the right: spin right')
    if slow:
        return ('Z', 'SP', 'derived',
                'front blocked, goal straight ahead: pivot right (tie: the right side, '
                'which the controller makes the freer one)')
    return ('SN', 'SP', 'derived',
            'front blocked, goal straight ahead: spin right (tie: the right side, which '
            'the controller makes the freer one)')


def _front_and_left(angle, speed):
    """Return the decision with the front and the left side blocked."""
    if speed == 'slow':
        return ('Z', 'SP', 'Table 3 #3' if angle == 'Z' else 'derived',
                'front and left blocked: pivot right, whatever the goal')
    return ('SN', 'SP', 'Table 3 #7, #9' if (angle, speed) == ('N', 'fast') else 'derived',
            'front and left blocked: spin right, whatever the goal')


def _front_and_right(angle, speed):
    """Return the decision with the front and the right side blocked."""
    if speed == 'slow':
        return 'SP', 'Z', 'derived', 'front and right blocked: pivot left (mirror of #3)'
    return ('SP', 'SN', 'Table 3 #6, #8' if (angle, speed) == ('N', 'fast') else 'derived',
            'front and right blocked: spin left, whatever the goal')


def _boxed_in(angle, speed):
    """Return the decision with all three sides blocked."""
    if angle == 'P':
        return ('BP', 'BN', 'derived',
                'boxed in, goal to the left: spin left fast (mirror of #4)')
    source = 'Table 3 #4' if (angle, speed) == ('Z', 'slow') else 'derived'
    tie = (' (tie: the right side as #4, which the controller makes the freer one)'
           if angle == 'Z' else '')
    return 'BN', 'BP', source, 'boxed in: spin right fast' + tie


#: (front, left, right) blocked -> the decision of that situation.
_SITUATIONS = {
    (False, False, False): _free,
    (False, True, False): _left_only,
    (False, False, True): _right_only,
    (False, True, True): _corridor,
    (True, False, False): _front_only,
    (True, True, False): _front_and_left,
    (True, False, True): _front_and_right,
    (True, True, True): _boxed_in,
}


def _decide(front, left, right, angle, speed):
    """Return ``(wr, wl, source, note)`` for one input combination (the design of the table)."""
    return _SITUATIONS[(bool(front), bool(left), bool(right))](angle, speed)


def _build_rules():
    """Enumerate all 72 input combinations in a fixed order and decide each one."""
    rows = []
    for front, left, right, angle, speed in itertools.product(
            DISTANCE_TERMS, DISTANCE_TERMS, DISTANCE_TERMS, ANGLE_TERMS, SPEED_TERMS):
        wr, wl, source, note = _decide(front == POSSIBLE, left == POSSIBLE, right == POSSIBLE,
                                       angle, speed)
        rows.append(Rule(front, left, right, angle, speed, wr, wl, source, note))
    return tuple(rows)


#: The 72 rules, ordered front, left, right, angle, speed (last varies fastest).
RULES = _build_rules()

#: The rows whose input combination is its own mirror image but whose output is not: front
#: blocked and on heading, with both sides alike. All of them turn right (boxed in: as Table 3
#: #4), and ``FuzzyCollisionController`` mirrors its inputs so that the right side is always
#: the freer one (:func:`mirror_inputs`): every tie then turns toward more room, and two rows
#: that fire together never turn opposite ways (a front-only tie turning left blended with
#: "front and left blocked: turn right" cancelled, and the robot stood still).
TIE_BREAK_ROWS = tuple(
    index for index, rule in enumerate(RULES)
    if rule.left == rule.right and rule.angle == 'Z' and rule.wr != rule.wl)


def mirror_inputs(front, left, right, angle_error, speed_demand):
    """Return the crisp inputs of the mirror image: left and right swapped, angle negated."""
    return front, right, left, -angle_error, speed_demand


def mirror_rule(rule):
    """Return the antecedents and outputs of the mirror image of ``rule``.

    Mirroring swaps left and right sensors, N and P angle errors, and the two wheels.
    """
    return Rule(rule.front, rule.right, rule.left, ANGLE_MIRROR[rule.angle], rule.speed,
                rule.wl, rule.wr, rule.source, rule.note)


def _mirror_index():
    """Return, per rule index, the index of the rule whose antecedents are its mirror image."""
    index = {(r.front, r.left, r.right, r.angle, r.speed): i for i, r in enumerate(RULES)}
    return tuple(index[(m.front, m.left, m.right, m.angle, m.speed)]
                 for m in map(mirror_rule, RULES))


#: ``MIRROR_INDEX[i]``: the rule that fires on the mirror image of the inputs rule ``i`` fires on.
MIRROR_INDEX = _mirror_index()


def paper_rows_cited(rule):
    """Return the Table 3 row numbers a rule's ``source`` cites (empty for derived rows)."""
    if not rule.source.startswith('Table 3'):
        return ()
    return tuple(int(part.strip().lstrip('#')) for part in rule.source[len('Table 3'):].split(','))


def _short(term):
    """Abbreviate a distance term for the table."""
    return {POSSIBLE: 'Possible', NOT_POSSIBLE: 'Not-Possible'}.get(term, term)


def rules_markdown():
    """Return the 72-row rule table as a Markdown table (pasted into docs/fuzzy_rules.md)."""
    lines = ['| # | Front | Left | Right | Angle_Error | Speed_Demand | Wr | Wl | source | note |',
             '|---|---|---|---|---|---|---|---|---|---|']
    for index, rule in enumerate(RULES):
        lines.append('| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |'.format(
            index, _short(rule.front), _short(rule.left), _short(rule.right), rule.angle,
            rule.speed.capitalize(), rule.wr, rule.wl, rule.source, rule.note))
    return '\n'.join(lines) + '\n'
