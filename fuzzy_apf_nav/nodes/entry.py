"""The nodes' console scripts, which ``ros2 run fuzzy_apf_nav <node>`` and ``ros2 launch`` start.

A script imports this module only; its function then imports the node's module and calls that
module's ``main``. So a Ctrl-C (or a launcher's SIGINT) that comes while the node's modules
are still being imported, in its first 0.3-1 s (the planner's scipy), ends the process with exit
code 0 and no traceback, as a later one does (``ros.node_tools.run``); it used to print the
import's traceback and end the process by SIGINT (-2), a crash to ``ros2 launch``. A Ctrl-C
before this module is imported (the first milliseconds of the interpreter) is Python's own.

The launcher starts the same modules with ``python -m`` (``harness.graph.NODES``).
"""

import importlib

from fuzzy_apf_nav.ros.node_signals import interrupt_once, settle_before_exit


def node_entry(module: str):
    """Return the console script function of the node in ``module`` (its ``module`` attribute)."""
    def main(args=None):
        interrupt_once()
        try:
            node_main = importlib.import_module(module).main
        except KeyboardInterrupt:       # nothing of the node exists yet, nothing to shut down
            settle_before_exit()
            return 0
        return node_main(args)

    main.module = module
    main.__doc__ = f'Import {module} and return what its main(args) returns; 0 on a Ctrl-C first.'
    return main


planner = node_entry('fuzzy_apf_nav.nodes.planner')
fuzzy_controller = node_entry('fuzzy_apf_nav.nodes.fuzzy_controller')
pid_controller = node_entry('fuzzy_apf_nav.nodes.pid_controller')
simulator = node_entry('sim_world.simulator_node')
recorder = node_entry('fuzzy_apf_nav.nodes.recorder')
live_view = node_entry('fuzzy_apf_nav.nodes.live_view')
