"""Evaluation of the navigation.

The benchmark and its suites, the benchmark page, the soak test and the speed figures.
"""
