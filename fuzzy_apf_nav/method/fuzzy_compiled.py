"""A compiled, vectorised evaluator that reproduces scikit-fuzzy's Mamdani inference.

``CompiledFuzzySystem.from_control_system`` reads a ``skfuzzy.control.ControlSystem``
(universes, sampled term membership arrays, rules) and evaluates it with a few numpy calls.
It reproduces, step by step, what scikit-fuzzy 0.5.0's ``ControlSystemSimulation.compute``
does, so the crisp outputs agree to rounding (about 1e-15):

1. Fuzzification. Each crisp input is clipped to its universe ``[u_0, u_n]`` and every term's
   degree is the linear interpolation of its sampled membership array, ``np.interp``.
2. Firing. A rule's strength is the minimum of its antecedent degrees (AND = ``fmin``).
3. Activation and accumulation. Each output term's cut level is
   ``c_t = max over rules r with consequent t of (weight_r * firing_r)``.
4. Aggregation on an upsampled universe. For each term with a cut, scikit-fuzzy adds the points
   where the term's sampled membership crosses its cut level (between grid points ``i, i+1``:
   ``x = x_i + (c - m_i) (x_{i+1} - x_i) / (m_{i+1} - m_i)``) to the universe grid; on that
   set of points the aggregate is ``y(x) = max_t min(c_t, m_t(x))``, with ``m_t`` interpolated.
5. Centroid. The aggregate is taken as linear between consecutive points, so
   ``area = sum dx (y_1 + y_2) / 2`` and
   ``moment = sum dx (x_1 (2 y_1 + y_2) + x_2 (y_1 + 2 y_2)) / 6``; the output is
   ``moment / area``. (scikit-fuzzy writes the same segment integrals as rectangle, triangle
   and trapezoid cases; they are algebraically this formula.)

Here step 4 finds the crossing points by binary search on the rising and falling halves of
each term's membership array, which is why every output term must be unimodal (non-decreasing
up to its peak, non-increasing after it; checked when compiling). A cut of 0 adds crossing
points that lie on grid points, so it changes nothing and is skipped.

No rule firing: when every output term's cut is 0 the aggregate is empty. scikit-fuzzy (in its
default ``lenient`` mode) then leaves that output out of ``sim.output``; the compiled system
returns ``nan`` for it. Inputs must not be NaN (``ValueError``); +-inf is clipped like any
value outside the universe, as scikit-fuzzy does.
"""

from collections import namedtuple
import math

import numpy as np

#: Separation between the rows of the concatenated search arrays (memberships lie in [0, 1]).
_ROW_OFFSET = 4.0
#: Batch block size: bounds the temporary (block, outputs, terms, grid) arrays.
_BLOCK = 512
_EPS = np.finfo(float).eps
_max = np.maximum.reduce
_min = np.minimum.reduce
_sum = np.add.reduce

Explanation = namedtuple('Explanation', 'outputs memberships firing')


class _OutputGroup:
    """Output variables sharing one universe grid, stacked for vectorised aggregation."""

    def __init__(self, universe, mfs_per_output, cut_rows, zero_row):
        """Precompute per-cell lines, grid integrals and the crossing search arrays.

        ``mfs_per_output`` is a list (one per output) of lists of sampled membership arrays;
        ``cut_rows`` the matching indices into the global cut vector; padding terms (when
        outputs have different numbers of terms) read the always-zero cut ``zero_row``.
        """
        x = np.asarray(universe, dtype=float)
        n = x.size
        if n < 2 or np.any(np.diff(x) <= 0.0):
            raise ValueError('output universes must be strictly increasing with >= 2 points')
        outputs, terms = len(mfs_per_output), max(len(mfs) for mfs in mfs_per_output)
        count = outputs * terms
        self.x, self.n, self.outputs, self.terms = x, n, outputs, terms
        self.m = np.zeros((outputs, terms, n))
        self.cut_index = np.full((outputs, terms), zero_row, dtype=int)
        for o, mfs in enumerate(mfs_per_output):
            for t, mf in enumerate(mfs):
                self.m[o, t] = mf
                self.cut_index[o, t] = cut_rows[o][t]
        self.identity_cuts = bool(np.array_equal(self.cut_index.ravel(), np.arange(count)))
        dx = np.diff(x)
        rows = self.m.reshape(count, n)
        # Per row and cell j: (m_j, slope_j) for interpolation, m(x) = slope_j (x - x_j) + m_j.
        slope = np.diff(rows, axis=1) / dx
        self.cells = np.stack([rows[:, :-1], slope], axis=2).reshape(count * (n - 1), 2)
        peak, starts = self._build_search(rows)
        self._build_crossings(rows, dx, peak, starts)
        self._build_slots(dx)

    def _build_search(self, rows):
        """Build the crossing search array; return each row's peak index and halves' starts.

        Per row its rising half (up to the peak), then per row its falling half reversed (also
        non-decreasing), each shifted by a row offset.
        """
        count = rows.shape[0]
        peak = np.argmax(rows, axis=1)
        halves = [row[:peak[r] + 1] for r, row in enumerate(rows)]
        halves += [row[peak[r]:][::-1] for r, row in enumerate(rows)]
        starts, offset = [], 0
        for half in halves:
            if np.any(np.diff(half) < 0.0):
                raise ValueError('output term membership arrays must be unimodal')
            starts.append(offset)
            offset += half.size
        self.search = np.concatenate([half + _ROW_OFFSET * h for h, half in enumerate(halves)])
        self.search_offset = _ROW_OFFSET * np.arange(2 * count)
        self.search_start = np.asarray(starts)
        return peak, starts

    def _build_crossings(self, rows, dx, peak, starts):
        """Build the tables of the crossing cell and line over the global search position.

        Slot h < count: rising crossing of row h, in cell pos - 1, exists if 1 <= pos <= peak.
        Slot h >= count: falling crossing of row h - count, in cell n - 1 - pos, exists if
        1 <= pos <= n - 1 - peak. Tables over the global search position g = start_h + pos:
        the cell, and (m_j, dx_j / (m_{j+1} - m_j)) of the slot's own row in that cell;
        all zero where there is no crossing (such a slot is parked at x_0 with offset 0).
        """
        count, n = rows.shape
        size = self.search.size + 1
        self.cross_cell = np.zeros(size, dtype=int)
        self.cross_line = np.zeros((size, 2))
        for h in range(2 * count):
            row = h % count
            if h < count:
                positions = np.arange(1, peak[row] + 1)
                cells = positions - 1
            else:
                positions = np.arange(1, n - peak[row])
                cells = n - 1 - positions
            g = starts[h] + positions
            self.cross_cell[g] = cells
            self.cross_line[g, 0] = rows[row, cells]
            gain = rows[row, cells + 1] - rows[row, cells]
            self.cross_line[g, 1] = np.divide(dx[cells], gain, out=np.zeros_like(gain),
                                              where=gain != 0.0)

    def _build_slots(self, dx):
        """Build the per-slot indices, the per-cell facts and the final integral matrices."""
        x, n, terms = self.x, self.n, self.terms
        count = self.outputs * terms
        # Integrals of the grid hat functions phi_k and of x phi_k (half hats at the ends).
        left_gap = np.concatenate([[0.0], dx])
        right_gap = np.concatenate([dx, [0.0]])
        previous = np.concatenate([[x[0]], x[:-1]])
        following = np.concatenate([x[1:], [x[-1]]])
        hat = 0.5 * (left_gap + right_gap)
        self.slot_row = np.concatenate([np.arange(count)] * 2)
        slot_output = self.slot_row // terms
        # For each slot, the rows of its own output (to evaluate the aggregate there).
        self.slot_terms = slot_output[:, None] * terms + np.arange(terms)[None, :]
        self.slot_terms_cells = self.slot_terms * (n - 1)
        self.slot_grid = slot_output * n
        self.slot_key = slot_output * (x[-1] - x[0] + 1.0)
        # Per cell: width, 2 x_j + x_{j+1} (= L + x_j + R for a lone crossing), 1 / width.
        self.cell_info = np.stack([dx, 2.0 * x[:-1] + x[1:], 1.0 / dx], axis=1)
        self.grid_pair = np.array([0, 1])
        owners_sorted = np.sort(slot_output)
        self.same_owner = owners_sorted[1:] == owners_sorted[:-1]
        self.x_next = np.append(x[1:], x[-1])
        # One matrix maps [y_grid, hat areas, hat moments] to [areas, moments] per output.
        self.weights = self._weights(hat, hat * (previous + x + following) / 3.0, slot_output)
        self.weights_sorted = self._weights(hat, hat * (previous + x + following) / 3.0,
                                            owners_sorted)

    def _weights(self, grid_area, grid_moment, owners):
        """Build the (outputs n + 4 count, 2 outputs) matrix of the final integrals."""
        n, outputs, slots = self.n, self.outputs, owners.size
        w = np.zeros((outputs * n + 2 * slots, 2 * outputs))
        for o in range(outputs):
            w[o * n:(o + 1) * n, o] = grid_area
            w[o * n:(o + 1) * n, outputs + o] = grid_moment
        w[outputs * n + np.arange(slots), owners] = 0.5
        w[outputs * n + slots + np.arange(slots), outputs + owners] = 1.0 / 6.0
        return w

    def crisp(self, cuts):
        """Return the centroids (B, outputs) for cut levels ``cuts`` (B, outputs, terms).

        The polyline through the grid and the crossing points is the grid polyline ``g``
        plus, at each crossing ``x_i`` with neighbours ``L_i < x_i < R_i`` on the refined
        point set, a hat of height ``d_i = y(x_i) - g(x_i)``. So
        ``area = sum_k a_k y_k + sum_i d_i (R_i - L_i) / 2`` and
        ``moment = sum_k b_k y_k + sum_i d_i (R_i - L_i) (L_i + x_i + R_i) / 6``, with ``a_k``
        and ``b_k`` the integrals of the grid hat functions and of ``x`` times them.
        """
        b = cuts.shape[0]
        n = self.n
        # Aggregate on the grid, y_k = max_t min(c_t, m_t(x_k)).
        y_grid = _max(np.minimum(self.m, cuts[..., None]), axis=2)
        flat_cuts = cuts.reshape(b, self.outputs * self.terms)
        slot_cut = flat_cuts[:, self.slot_row]
        # Crossings: rising, first index k <= peak with m_k >= c (cell k - 1); falling, last
        # index j >= peak with m_j >= c (cell j); x = x_j + (c - m_j) dx_j / (m_{j+1} - m_j).
        g = np.searchsorted(self.search, slot_cut + self.search_offset)
        cell = self.cross_cell[g]
        own = self.cross_line[g]
        offset = (slot_cut - own[..., 0]) * own[..., 1]
        # y at the crossings: every term of the slot's output interpolated in the cell.
        line = self.cells[self.slot_terms_cells + cell[..., None]]
        values = line[..., 1] * offset[..., None] + line[..., 0]
        y_cross = _max(np.minimum(values, flat_cuts[:, self.slot_terms]), axis=2)
        # Minus the grid polyline there: the hat heights (exactly 0 for parked slots).
        grid_index = self.slot_grid + cell
        if b > 1:
            grid_index = grid_index + (np.arange(b) * (self.outputs * n))[:, None]
        ends = y_grid.reshape(-1)[grid_index[..., None] + self.grid_pair]
        info = self.cell_info[cell]
        y_left = ends[..., 0]
        height = y_cross - y_left - offset * (ends[..., 1] - y_left) * info[..., 2]
        # Neighbours on the refined point set are the cell's ends, unless two crossings of
        # one output share a cell (rare): then sort each output's crossings by position.
        counts = np.bincount(grid_index.reshape(-1), weights=(own[..., 1] != 0.0).reshape(-1))
        if not np.any(counts > 1.0):
            hat_area = height * info[..., 0]
            hat_moment = hat_area * (info[..., 1] + offset)
            weights = self.weights
        else:
            hat_area, hat_moment = self._sorted_hats(cell, offset, height)
            weights = self.weights_sorted
        stacked = np.concatenate([y_grid.reshape(b, -1), hat_area, hat_moment], axis=1)
        integrals = stacked @ weights
        area = integrals[:, :self.outputs]
        result = integrals[:, self.outputs:] / np.fmax(area, _EPS)
        return np.where(area > 0.0, result, np.nan)

    def _sorted_hats(self, cell, offset, height):
        """Return the hats' areas and moments with each output's crossings sorted by position.

        For two crossings of one output in one cell, each one's neighbour on the refined point
        set is the other crossing instead of the cell's end.
        """
        x = self.x
        b = cell.shape[0]
        x_cross = x[cell] + offset
        order = np.argsort(x_cross + self.slot_key, axis=1)
        if b > 1:
            order += (np.arange(b) * order.shape[1])[:, None]
        x_cross = x_cross.reshape(-1)[order]
        cell = cell.reshape(-1)[order]
        height = height.reshape(-1)[order]
        left, right = x[cell], self.x_next[cell]
        same = (cell[:, 1:] == cell[:, :-1]) & self.same_owner
        left[:, 1:] = np.where(same, x_cross[:, :-1], left[:, 1:])
        right[:, :-1] = np.where(same, x_cross[:, 1:], right[:, :-1])
        hat_area = height * (right - left)
        hat_moment = hat_area * (left + x_cross + right)
        return hat_area, hat_moment


class CompiledFuzzySystem:
    """A Mamdani system (min AND, max accumulation, centroid) compiled to numpy arrays.

    Build it with ``from_control_system``. ``input_names`` and ``output_names`` are the labels
    of the antecedents and consequents; ``rule_labels`` the rules in evaluation order.
    """

    def __init__(self, inputs, rules, outputs):
        """Compile from plain data.

        ``inputs``: list of ``(name, universe, {term: membership array})``.
        ``rules``: list of ``(label, [(input name, term)], [(output name, term, weight)])``.
        ``outputs``: list of ``(name, universe, {term: membership array})``.
        """
        self.input_names = tuple(name for name, _, _ in inputs)
        self.output_names = tuple(name for name, _, _ in outputs)
        self.rule_labels = tuple(label for label, _, _ in rules)
        zero_slot = self._compile_inputs(inputs)
        # Rules: antecedent slots, padded by repeating the first (min is idempotent).
        width_a = max(len(antecedent) for _, antecedent, _ in rules)
        self._rule_terms = np.full((len(rules) + 1, width_a), zero_slot, dtype=int)
        for r, (_, antecedent, _) in enumerate(rules):
            slots = [self.term_slot[item] for item in antecedent]
            self._rule_terms[r] = slots + [slots[0]] * (width_a - len(slots))
        cut_rows, mfs_per_output, group_keys, zero_row = self._compile_cuts(rules, outputs)
        # Group outputs that share a universe grid.
        self._groups = []
        assigned = [False] * len(outputs)
        for o in range(len(outputs)):
            if assigned[o]:
                continue
            members = [p for p in range(len(outputs)) if not assigned[p]
                       and group_keys[p].shape == group_keys[o].shape
                       and np.array_equal(group_keys[p], group_keys[o])]
            for p in members:
                assigned[p] = True
            group = _OutputGroup(group_keys[o], [mfs_per_output[p] for p in members],
                                 [cut_rows[p] for p in members], zero_row)
            self._groups.append((members, group))
        single = len(self._groups) == 1 and self._groups[0][0] == list(range(len(outputs)))
        self._single_group = self._groups[0][1] if single else None

    def _compile_inputs(self, inputs):
        """Build the inputs' ranges, interpolation table and kinks; return the zero slot."""
        lows, highs, width = [], [], 0.0
        for _, universe, _ in inputs:
            universe = np.asarray(universe, dtype=float)
            lows.append(universe.min())
            highs.append(universe.max())
            width = max(width, universe.max() - universe.min())
        self.low = np.asarray(lows)
        self.high = np.asarray(highs)
        self._low_list, self._high_list = self.low.tolist(), self.high.tolist()
        # One concatenated interpolation table: term s occupies [s * pitch, s * pitch + width].
        pitch = width + 1.0
        xp, fp, term_var, term_shift, self.term_slot = [], [], [], [], {}
        for a, (name, universe, terms) in enumerate(inputs):
            universe = np.asarray(universe, dtype=float)
            if np.any(np.diff(universe) <= 0.0):
                raise ValueError(f'universe of {name} must be strictly increasing')
            for term, mf in terms.items():
                slot = len(term_var)
                self.term_slot[(name, term)] = slot
                shift = slot * pitch - lows[a]
                xp.append(universe + shift)
                fp.append(np.asarray(mf, dtype=float))
                term_var.append(a)
                term_shift.append(shift)
        # One more slot whose membership is always 0: it feeds the always-zero rule.
        zero_slot = len(term_var)
        first = np.asarray(inputs[0][1], dtype=float)
        xp.append(first + (zero_slot * pitch - lows[0]))
        fp.append(np.zeros(first.size))
        term_var.append(0)
        term_shift.append(zero_slot * pitch - lows[0])
        self._input_kinks(inputs)
        self._xp = np.concatenate(xp)
        self._fp = np.concatenate(fp)
        self._term_var = np.asarray(term_var)
        self._term_shift = np.asarray(term_shift)
        return zero_slot

    def _input_kinks(self, inputs):
        """Store the kinks of the input membership functions (slope changes) and the ends."""
        self.input_vertices = {}
        for name, universe, terms in inputs:
            universe = np.asarray(universe, dtype=float)
            kinks = [universe[[0, -1]]]
            for mf in terms.values():
                bend = np.abs(np.diff(np.asarray(mf, dtype=float), 2)) > 1e-9
                kinks.append(universe[1:-1][bend])
            self.input_vertices[name] = np.unique(np.concatenate(kinks))

    def _compile_cuts(self, rules, outputs):
        """Build the cut-level rows: one per output term, fed by (rule, weight) contributions.

        Return ``(cut_rows, mfs_per_output, group_keys, zero_row)``: per output its rows, its
        membership arrays and its universe, and the last row, always zero (read by padding).
        """
        contributions = {}
        for r, (_, _, consequent) in enumerate(rules):
            for name, term, weight in consequent:
                contributions.setdefault((name, term), []).append((r, float(weight)))
        zero_rule = len(rules)
        contrib_rule, contrib_weight, row_start = [], [], []
        cut_rows = []
        mfs_per_output = []
        group_keys = []
        for name, universe, terms in outputs:
            rows, mfs = [], []
            for term, mf in terms.items():
                row_start.append(len(contrib_rule))
                for r, weight in contributions.get((name, term), [(zero_rule, 1.0)]):
                    contrib_rule.append(r)
                    contrib_weight.append(weight)
                rows.append(len(row_start) - 1)
                mfs.append(np.asarray(mf, dtype=float))
            cut_rows.append(rows)
            mfs_per_output.append(mfs)
            group_keys.append(np.asarray(universe, dtype=float))
        # A last row that is always zero, read by padding terms.
        row_start.append(len(contrib_rule))
        contrib_rule.append(zero_rule)
        contrib_weight.append(1.0)
        zero_row = len(row_start) - 1
        self._contrib_rule = np.asarray(contrib_rule)
        self._contrib_weight = np.asarray(contrib_weight)
        self._unit_weights = bool(np.all(self._contrib_weight == 1.0))
        self._row_start = np.asarray(row_start)
        return cut_rows, mfs_per_output, group_keys, zero_row

    @classmethod
    def from_control_system(cls, ctrl_system):
        """Read a ``skfuzzy.control.ControlSystem`` into a compiled system.

        Supported: rules whose antecedent is an AND of terms with ``and_func`` min, consequents
        with max accumulation and centroid defuzzification, unimodal output terms.
        """
        from skfuzzy.control.antecedent_consequent import accumulation_max
        from skfuzzy.control.rule import Rule
        from skfuzzy.control.term import Term, TermAggregate

        def and_terms(node):
            if isinstance(node, Term):
                return [node]
            if isinstance(node, TermAggregate) and node.kind == 'and':
                return and_terms(node.term1) + and_terms(node.term2)
            raise NotImplementedError(f'only AND of terms is supported, got {node!r}')

        # A Mamdani system without intermediate variables: the rule order does not matter.
        rules = []
        for rule in [node for node in ctrl_system.graph.nodes if isinstance(node, Rule)]:
            if rule.and_func not in (np.fmin, np.minimum):
                raise NotImplementedError('only the min AND operator is supported')
            antecedent = [(t.parent.label, t.label) for t in and_terms(rule.antecedent)]
            consequent = [(c.term.parent.label, c.term.label, c.weight)
                          for c in rule.consequent]
            rules.append((rule.label, antecedent, consequent))
        inputs = [(a.label, a.universe, {k: t.mf for k, t in a.terms.items()})
                  for a in ctrl_system.antecedents]
        outputs = []
        for c in ctrl_system.consequents:
            if c.defuzzify_method != 'centroid' or c.accumulation_method is not accumulation_max:
                raise NotImplementedError('only centroid with max accumulation is supported')
            outputs.append((c.label, c.universe, {k: t.mf for k, t in c.terms.items()}))
        return cls(inputs, rules, outputs)

    def _values(self, inputs, batch):
        """Stack the named inputs into a (B, inputs) array, refusing missing names and NaN."""
        missing = [name for name in self.input_names if name not in inputs]
        if missing:
            raise ValueError(f'missing inputs: {missing}')
        if batch:
            columns = [np.asarray(inputs[name], dtype=float).ravel()
                       for name in self.input_names]
            values = np.stack(columns, axis=1)
            if np.isnan(values).any():
                raise ValueError('inputs must not be NaN')
            return np.minimum(np.maximum(values, self.low), self.high)
        row = [float(inputs[name]) for name in self.input_names]
        if any(value != value for value in row):
            raise ValueError('inputs must not be NaN')
        return np.array([[min(max(value, low), high) for value, low, high
                          in zip(row, self._low_list, self._high_list)]])

    def _infer(self, values):
        """Run steps 1-5 on a (B, inputs) array clipped to the universes.

        Returns (outputs, memberships, firing); ``firing`` has one more column, the
        always-zero rule.
        """
        query = values[:, self._term_var] + self._term_shift
        memberships = np.interp(query, self._xp, self._fp)
        firing = _min(memberships[:, self._rule_terms], axis=2)  # the last rule: always 0
        contrib = firing[:, self._contrib_rule]
        if not self._unit_weights:
            contrib = contrib * self._contrib_weight
        cuts = np.maximum.reduceat(contrib, self._row_start, axis=1)
        if self._single_group is not None:
            group = self._single_group
            group_cuts = cuts[:, :-1] if group.identity_cuts else cuts[:, group.cut_index]
            return (group.crisp(group_cuts.reshape(-1, group.outputs, group.terms)),
                    memberships, firing)
        result = np.empty((values.shape[0], len(self.output_names)))
        for members, group in self._groups:
            result[:, members] = group.crisp(cuts[:, group.cut_index])
        return result, memberships, firing

    def evaluate(self, **inputs):
        """Evaluate one set of crisp inputs (by antecedent label); return {output: value}."""
        result, _, _ = self._infer(self._values(inputs, batch=False))
        return {name: float(result[0, o]) for o, name in enumerate(self.output_names)}

    def explain(self, **inputs):
        """Evaluate one input set and also return term degrees and rule firing strengths.

        Returns ``Explanation(outputs, memberships, firing)``: ``memberships`` maps
        ``(input, term)`` to its degree, ``firing`` maps rule label to its strength.
        """
        result, memberships, firing = self._infer(self._values(inputs, batch=False))
        outputs = {name: float(result[0, o]) for o, name in enumerate(self.output_names)}
        degrees = {key: float(memberships[0, slot]) for key, slot in self.term_slot.items()}
        strengths = dict(zip(self.rule_labels, firing[0, :-1].tolist()))
        return Explanation(outputs, degrees, strengths)

    def evaluate_batch(self, inputs):
        """Evaluate arrays of inputs (dict label -> array, equal sizes); return dict of arrays."""
        values = self._values(inputs, batch=True)
        out = np.empty((values.shape[0], len(self.output_names)))
        for start in range(0, values.shape[0], _BLOCK):
            out[start:start + _BLOCK] = self._infer(values[start:start + _BLOCK])[0]
        return {name: out[:, o] for o, name in enumerate(self.output_names)}


def reference_evaluate(simulation, inputs):
    """Evaluate ``inputs`` with a ``ControlSystemSimulation``; return its output dict.

    An output for which no rule fired is absent (scikit-fuzzy's lenient mode).
    """
    for name, value in inputs.items():
        simulation.input[name] = value
    simulation.compute()
    return dict(simulation.output)


def random_inputs(system, count, rng):
    """Draw ``count`` input sets (dict label -> array) for comparing evaluators.

    Each value is, independently: uniform over the universe (60 %), one of the input's
    membership vertices or universe ends (25 %), a vertex moved by a rounding-sized step
    (5 %), or outside the universe, including +-inf (10 %, clipped by both evaluators).
    """
    columns = {}
    for a, name in enumerate(system.input_names):
        low, high = system.low[a], system.high[a]
        vertices = system.input_vertices[name]
        values = rng.uniform(low, high, count)
        kind = rng.random(count)
        snap = (kind >= 0.6) & (kind < 0.9)
        values[snap] = rng.choice(vertices, snap.sum())
        nudge = (kind >= 0.85) & (kind < 0.9)
        values[nudge] += rng.choice([-1e-12, 1e-12], nudge.sum())
        outside = kind >= 0.9
        values[outside] = rng.choice([low - 1.0, high + 1.0, -np.inf, np.inf], outside.sum())
        columns[name] = values
    return columns


def reference_batch(ctrl_system, inputs):
    """Evaluate arrays of inputs with scikit-fuzzy's array mode.

    It is far faster per input than one ``compute`` per input and runs the same
    interpolation, rules and centroid (``find_memberships_nd``) for each element.
    """
    from skfuzzy.control import ControlSystemSimulation

    simulation = ControlSystemSimulation(ctrl_system)
    for name, values in inputs.items():
        simulation.input[name] = np.asarray(values, dtype=float)
    simulation.compute()
    return {name: np.asarray(value, dtype=float) for name, value in simulation.output.items()}


def max_difference(expected, got):
    """Largest |expected - got| over the outputs of two result dicts; inf if nan disagrees."""
    worst = 0.0
    for name, want in expected.items():
        want = np.asarray(want, dtype=float)
        value = np.asarray(got[name], dtype=float)
        if np.any(np.isnan(want) != np.isnan(value)):
            return math.inf
        finite = ~np.isnan(want)
        if finite.any():
            worst = max(worst, float(np.max(np.abs(want[finite] - value[finite]))))
    return worst
