# Fuzzy collision controller (fuzzy_apf_nav/nodes/fuzzy_controller.py): defaults of FuzzyParams.
fuzzy_controller:
  ros__parameters: {}
