"""The navigation pipeline: one control tick, composed per ``--controller`` preset.

Steps of the planner, the collision controller and the wheel control built from the method
and the additions; the presets; the DWA baseline.
"""
