"""The bench's aggregates and its table: one row per (controller, family) of the records."""


def _mean(values):
    """Return the mean of the non-None ``values``, or None if there are none."""
    values = [v for v in values if v is not None]
    return sum(values) / len(values) if values else None


def aggregate(records):
    """Return one aggregate per (controller, family), in the records' order of appearance.

    Rates are fractions of the group's runs; ``mean_time_s``, ``mean_path_m`` and
    ``mean_path_ratio`` are over its reached runs; ``min_clearance_m`` is the smallest of its
    runs' minimum clearances (``mean_min_clearance_m`` their mean).
    """
    groups = {}
    for record in records:
        groups.setdefault((record['controller'], record['family']), []).append(record)
    out = []
    for (controller, family), group in groups.items():
        count = len(group)
        reached = [r for r in group if r['outcome'] == 'reached']
        clearances = [r['min_clearance_m'] for r in group if r['min_clearance_m'] is not None]
        out.append({
            'controller': controller, 'family': family, 'runs': count,
            'success_rate': len(reached) / count,
            'collision_rate': sum(1 for r in group if r['outcome'] == 'collided'
                                  or (r.get('collisions') or 0) > 0) / count,
            'timeout_rate': sum(1 for r in group if r['outcome'] == 'timeout') / count,
            'stalled_rate': sum(1 for r in group if r['outcome'] == 'timeout'
                                and r.get('stalled')) / count,
            'mean_time_s': _mean([r['time_to_goal_s'] for r in reached]),
            'mean_path_m': _mean([r['path_length_m'] for r in reached]),
            'mean_path_ratio': _mean([r['path_ratio'] for r in reached]),
            'min_clearance_m': min(clearances) if clearances else None,
            'mean_min_clearance_m': _mean(clearances),
        })
    return out


def _cell(value, digits=2, percent=False):
    """Return ``value`` formatted for the table ('-' for None)."""
    if value is None:
        return '-'
    return f'{100.0 * value:.0f}%' if percent else f'{value:.{digits}f}'


TABLE_COLUMNS = (('controller', 'controller'), ('family', 'family'), ('runs', 'runs'),
                 ('success', 'success_rate'), ('collision', 'collision_rate'),
                 ('timeout', 'timeout_rate'), ('of it stalled', 'stalled_rate'),
                 ('time s', 'mean_time_s'),
                 ('path m', 'mean_path_m'), ('ratio', 'mean_path_ratio'),
                 ('min clr m', 'min_clearance_m'))


def table_rows(aggregates):
    """Return the aggregate table as rows of text cells (header first)."""
    rows = [[title for title, _ in TABLE_COLUMNS]]
    for item in aggregates:
        row = []
        for _, key in TABLE_COLUMNS:
            value = item[key]
            if key.endswith('_rate'):
                row.append(_cell(value, percent=True))
            elif isinstance(value, str) or key == 'runs':
                row.append(str(value))
            else:
                row.append(_cell(value, 3 if key == 'mean_path_ratio' else 2))
        rows.append(row)
    return rows


def format_table(aggregates):
    """Return the aggregate table as aligned text for the terminal."""
    rows = table_rows(aggregates)
    widths = [max(len(row[k]) for row in rows) for k in range(len(rows[0]))]
    return '\n'.join('  '.join(cell.ljust(w) for cell, w in zip(row, widths)) for row in rows)
