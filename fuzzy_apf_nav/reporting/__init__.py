"""A run's results as people read them.

``summary.json``, the trajectory and time-series figures, reports rebuilt from bags.
"""
