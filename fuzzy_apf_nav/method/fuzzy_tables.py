"""The controller's fuzzy sets and rules as plain numpy data, built without scikit-fuzzy.

:func:`fuzzy_tables` returns ``(inputs, rules, outputs)`` in the form
``CompiledFuzzySystem(inputs, rules, outputs)`` takes, for a ``FuzzyParams``: the universes
and membership arrays of ``method.fuzzy`` (its module text) and the 72 rules of
``method.fuzzy_rules.RULES`` (AND of five terms, two consequents of weight 1).

Contract: every array equals, bit for bit, the one scikit-fuzzy's ``zmf``, ``trimf`` and
``trapmf`` give on the same universe (``test_fuzzy.py`` compares them and the compiled
systems' outputs), so a node that compiles its system from here drives exactly as the in-process
loop. scikit-fuzzy itself (with networkx and matplotlib behind it: about a second and 60 MB per
process) stays the reference of the tests and of ``ReferenceController``.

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


def grid(low, high, step):
    """Return a uniform universe from ``low`` to ``high`` (both included), spacing ~``step``."""
    return np.linspace(low, high, int(round((high - low) / step)) + 1)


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


def wheel_terms(universe, peaks):
    """Return ``{term: triangle}`` of the wheel outputs: each spans its neighbours' peaks."""
    return {term: triangle(universe, max(-1.0, peaks[term] - 0.5), peaks[term],
                           min(1.0, peaks[term] + 0.5)) for term in WHEEL_TERMS}


def fuzzy_tables(params, sensors, output_names, wheel_peaks, rule_label):
    """Return ``(inputs, rules, outputs)`` of the controller for ``params`` (module text)."""
    distance = grid(0.0, params.max_range, params.distance_step)
    possible = z_shape(distance, params.possible_full, params.possible_zero)
    inputs = [(name, distance, {POSSIBLE: possible, NOT_POSSIBLE: 1.0 - possible})
              for name in sensors]
    angle = grid(-math.pi, math.pi, params.angle_step)
    w = params.angle_zero_width
    shapes = {'N': trapezoid(angle, -math.pi, -math.pi, -w, 0.0),
              'Z': triangle(angle, -w, 0.0, w),
              'P': trapezoid(angle, 0.0, w, math.pi, math.pi)}
    inputs.append(('angle_error', angle, {term: shapes[term] for term in ANGLE_TERMS}))
    speed = grid(0.0, 1.0, params.speed_step)
    peaks = {'slow': 0.0, 'medium': 0.5, 'fast': 1.0}
    inputs.append(('speed_demand', speed, {
        term: triangle(speed, max(0.0, peaks[term] - 0.5), peaks[term],
                       min(1.0, peaks[term] + 0.5)) for term in SPEED_TERMS}))
    wheel = grid(-1.0, 1.0, params.output_step)
    outputs = [(name, wheel, wheel_terms(wheel, wheel_peaks)) for name in output_names]
    wr, wl = output_names
    rules = [(rule_label(index),
              [('front', row.front), ('left', row.left), ('right', row.right),
               ('angle_error', row.angle), ('speed_demand', row.speed)],
              [(wr, row.wr, 1.0), (wl, row.wl, 1.0)])
             for index, row in enumerate(RULES)]
    return inputs, rules, outputs
