# Recorder (fuzzy_apf_nav/nodes/recorder.py): topics default to the whole graph.
recorder:
  ros__parameters: {}
