"""The ``--controller`` presets: which parts of the method a run uses (no heavy imports).

``CONTROLLERS[name] = (planner variant, collision-avoidance mode, escape on)``: ``apf`` is the
classic repulsion (eq. 4-5) with a plain heading tracker, ``modified_apf`` the paper's
repulsion (eq. 9-12) with the same tracker, ``fuzzy_apf`` the paper's method (eq. 9-12 and the
fuzzy collision controller of section VII) with the local-minimum escape.
"""

CONTROLLERS = {
    'apf': ('apf', 'follow', False),
    'modified_apf': ('modified_apf', 'follow', False),
    'fuzzy_apf': ('modified_apf', 'fuzzy', True),
}
