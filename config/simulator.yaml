# Simulator defaults (sim_world/simulator_node.py). Units SI.
simulator:
  ros__parameters:
    lockstep: true
    real_time_factor: 1.0
    control_period: 0.05
    physics_dt: 0.005
    step_timeout: 2.0
