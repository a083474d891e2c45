"""The paper's method, with no ROS and no simulator.

The APF (eq. 1-12), the fuzzy collision controller of section VII (sets, rules, inference
and the compiled evaluator), the PID of eq. 13 and PSO.
"""
