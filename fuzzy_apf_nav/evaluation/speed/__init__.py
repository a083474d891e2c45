"""The speed figures of ``make bench``.

Fuzzy evaluator, simulator, closed loop, node callbacks and PSO.
"""
