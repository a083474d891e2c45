"""The controllers a run can use and the bench compares (no heavy imports).

``CONTROLLERS[name] = (planner variant, collision-avoidance mode, escape on)`` are the
``--controller`` presets of the navigation pipeline: ``apf`` is the classic repulsion (eq. 4-5)
with a plain heading tracker, ``modified_apf`` the paper's repulsion (eq. 9-12) with the same
tracker, ``fuzzy_apf`` the paper's method (eq. 9-12 and the fuzzy collision controller of
section VII) with the local-minimum escape.

``BASELINES`` are controllers of their own pipelines, with no preset: ``dwa``, the dynamic
window approach (``pipeline/dwa.py``). :data:`COMPARED` is the one table of the comparable
controllers, in the order the bench runs and tabulates them.
"""

CONTROLLERS = {
    'apf': ('apf', 'follow', False),
    'modified_apf': ('modified_apf', 'follow', False),
    'fuzzy_apf': ('modified_apf', 'fuzzy', True),
}

#: Controllers with a pipeline of their own (no ``CONTROLLERS`` preset).
BASELINES = ('dwa',)

#: Every controller the bench compares: the presets, then the baselines.
COMPARED = tuple(CONTROLLERS) + BASELINES
