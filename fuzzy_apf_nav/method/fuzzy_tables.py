"""The controller's fuzzy sets and rules as plain numpy data, built without scikit-fuzzy.

:func:`fuzzy_tables` returns ``(inputs, rules, outputs)`` in the form
``CompiledFuzzySystem(inputs, rules, outputs)`` takes, for a ``FuzzyParams``: the universes
and membership arrays of ``method.fuzzy`` (its module text) and the 72 rules of
``method.fuzzy_rules.RULES`` (AND of five terms, two consequents of weight 1).

Contract: every array equals, bit for bit, the one scikit-fuzzy's ``zmf``, ``trimf`` and
``trapmf`` give on the same universe (``test_fuzzy.py`` compares them and the compiled
systems' outputs), so a node that compiles its system from here drives exactly as the in-process
loop. scikit-fuzzy itself (with networkx and matplotlib behind it: about a second and 60 MB per
process) stays the reference of the tests and of ``ReferenceController``, which builds its sets
from the same universes and corners (:func:`universes`, :func:`angle_corners`,
:func:`peak_corners`) with scikit-fuzzy's own functions.

The shapes, with the same floating-point operations as scikit-fuzzy so that the values agree:

- ``z_shape(x, a, b)``: 1 below ``a``; ``1 - 2 ((x - a) / (b - a))^2`` up to the middle
  ``(a + b) / 2``; ``2 ((x - b) / (b - a))^2`` up to ``b``; 0 from ``b``.
- ``triangle(x, a, b, c)``: 0 outside ``(a, c)``; ``(x - a) / (b - a)`` rising, ``(c - x) /
  (c - b)`` falling; 1 at ``b``.
- ``trapezoid(x, a, b, c, d)``: the rising edge of ``triangle(a, b, b)``, 1 between ``b`` and
  ``c``, the falling edge of ``triangle(c, c, d)``, 0 outside ``[a, d]``.
"""

import math

import numpy as np

from fuzzy_apf_nav.method.fuzzy_rules import (ANGLE_TERMS, NOT_POSSIBLE, POSSIBLE, RULES,
                                              SPEED_TERMS, WHEEL_TERMS)


SENSORS = ('front', 'left', 'right')
OUTPUT_NAMES = ('wr', 'wl')
#: Peaks of the wheel-speed triangles (each spans its neighbours' peaks, clamped to [-1, 1]).
WHEEL_PEAKS = {'BN': -1.0, 'SN': -0.5, 'Z': 0.0, 'SP': 0.5, 'BP': 1.0}
#: Peaks of the speed-demand triangles (each spans its neighbours' peaks, clamped to [0, 1]).
SPEED_PEAKS = {'slow': 0.0, 'medium': 0.5, 'fast': 1.0}


def rule_label(index):
    """Label of rule ``index`` of ``RULES`` in the control system."""
    return f'rule_{index:02d}'


def grid(low, high, step):
    """Return a uniform universe from ``low`` to ``high`` (both included), spacing ~``step``."""
    return np.linspace(low, high, int(round((high - low) / step)) + 1)


def universes(params):
    """Return the universes ``(distance, angle, speed, wheel)`` of ``params``."""
    return (grid(0.0, params.max_range, params.distance_step),
            grid(-math.pi, math.pi, params.angle_step),
            grid(0.0, 1.0, params.speed_step),
            grid(-1.0, 1.0, params.output_step))


def peak_corners(peak, low, high):
    """Return ``(a, b, c)`` of a triangle peaking at ``peak``, 0.5 wide each side, clamped."""
    return max(low, peak - 0.5), peak, min(high, peak + 0.5)


def angle_corners(width):
    """Return the corners of ``N`` and ``P`` (trapezoids) and ``Z`` (triangle) for ``width``."""
    return {'N': (-math.pi, -math.pi, -width, 0.0), 'Z': (-width, 0.0, width),
            'P': (0.0, width, math.pi, math.pi)}


def z_shape(x, a, b):
    """Return the z-shaped membership of universe ``x`` (module text)."""
    y = np.ones(len(x))
    middle = (a + b) / 2.
    upper = np.logical_and(a <= x, x < middle)
    y[upper] = 1 - 2. * ((x[upper] - a) / (b - a)) ** 2.
    lower = np.logical_and(middle <= x, x <= b)
    y[lower] = 2. * ((x[lower] - b) / (b - a)) ** 2.
    y[x >= b] = 0
    return y


def triangle(x, a, b, c):
    """Return the triangular membership of universe ``x`` (module text)."""
    y = np.zeros(len(x))
    if a != b:
        rising = np.logical_and(a < x, x < b)
        y[rising] = (x[rising] - a) / float(b - a)
    if b != c:
        falling = np.logical_and(b < x, x < c)
        y[falling] = (c - x[falling]) / float(c - b)
    y[x == b] = 1
    return y


def trapezoid(x, a, b, c, d):
    """Return the trapezoidal membership of universe ``x`` (module text)."""
    y = np.ones(len(x))
    left = x <= b
    y[left] = triangle(x[left], a, b, b)
    right = x >= c
    y[right] = triangle(x[right], c, c, d)
    y[np.logical_or(x < a, x > d)] = 0.0
    return y


def fuzzy_tables(params):
    """Return ``(inputs, rules, outputs)`` of the controller for ``params`` (module text)."""
    distance, angle, speed, wheel = universes(params)
    possible = z_shape(distance, params.possible_full, params.possible_zero)
    inputs = [(name, distance, {POSSIBLE: possible, NOT_POSSIBLE: 1.0 - possible})
              for name in SENSORS]
    corners = angle_corners(params.angle_zero_width)
    inputs.append(('angle_error', angle, {
        term: (trapezoid if len(corners[term]) == 4 else triangle)(angle, *corners[term])
        for term in ANGLE_TERMS}))
    inputs.append(('speed_demand', speed, {
        term: triangle(speed, *peak_corners(SPEED_PEAKS[term], 0.0, 1.0))
        for term in SPEED_TERMS}))
    outputs = [(name, wheel, {term: triangle(wheel, *peak_corners(WHEEL_PEAKS[term], -1.0, 1.0))
                              for term in WHEEL_TERMS}) for name in OUTPUT_NAMES]
    wr, wl = OUTPUT_NAMES
    rules = [(rule_label(index),
              [('front', row.front), ('left', row.left), ('right', row.right),
               ('angle_error', row.angle), ('speed_demand', row.speed)],
              [(wr, row.wr, 1.0), (wl, row.wl, 1.0)])
             for index, row in enumerate(RULES)]
    return inputs, rules, outputs
