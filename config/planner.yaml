# APF planner defaults (fuzzy_apf_nav/nodes/planner.py): eq. 1-12 of the paper.
planner:
  ros__parameters:
    variant: modified_apf
    zeta: 1.0
    eta: 1.0
    d0: 1.5
    n: 2.0
    max_speed: 1.0
    min_speed: 0.1
    slow_radius: 1.0
    goal_tolerance: 0.3
