# Live view (fuzzy_apf_nav/nodes/live_view.py): the graph's topics over the Foxglove WebSocket
# protocol, and the goals a Foxglove client publishes on /goal_pose passed on to the graph.
# `topics` defaults to the recorder's graph topics plus /tf and /tf_static.
live_view:
  ros__parameters:
    address: 127.0.0.1        # '0.0.0.0' serves every interface
    port: 8765                # 0 picks a free port (logged as 'live view: ws://HOST:PORT')
