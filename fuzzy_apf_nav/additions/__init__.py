"""Our additions to the paper's method, each in its own module with its own settings.

The sensed obstacle map, the local-minimum escape and its path search.
"""
