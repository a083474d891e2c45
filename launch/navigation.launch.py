"""Launch the fuzzy_apf_nav graph on a full ROS 2 install: ``ros2 launch fuzzy_apf_nav ...``.

The same nodes as the Python launcher (``fuzzy-apf-nav run``, table
``fuzzy_apf_nav.launcher.NODES``): simulator, planner, fuzzy_controller, pid_controller and
recorder, each with its params file from the package's share directory
(``share/fuzzy_apf_nav/config/<node>.yaml``), ``use_sim_time`` true for every node but the
simulator (which owns ``/clock``), and no remappings (the topic names are the design card's).
Unlike the launcher, nothing sends the goal: publish ``/goal_pose`` (RViz or Foxglove "2D Goal
Pose", or ``ros2 topic pub``) and the robot goes.

Arguments: ``world`` (installed name or YAML path), ``variant`` (planner: ``apf`` or
``modified_apf``), ``mode`` (fuzzy_controller: ``fuzzy`` or ``follow``), ``record`` (``true``
starts the recorder) and ``bag`` (the bag folder to create).
"""

import os
import time

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = 'fuzzy_apf_nav'
#: node (= executable and params file name): uses simulated time
NODES = {
    'simulator': False,
    'planner': True,
    'fuzzy_controller': True,
    'pid_controller': True,
    'recorder': True,
}
#: Remappings per node: none, the topic names are the graph's own (see docs/ros_interface.md).
REMAPPINGS = {name: [] for name in NODES}


def launch_arguments():
    """Return the declared arguments: world, variant, mode, record, bag."""
    return [
        DeclareLaunchArgument('world', default_value='paper_static',
                              description='world to simulate: installed name or YAML path'),
        DeclareLaunchArgument('variant', default_value='modified_apf',
                              description='planner variant: apf (eq. 1-8) or modified_apf '
                                          '(eq. 9-12)'),
        DeclareLaunchArgument('mode', default_value='fuzzy',
                              description='fuzzy_controller mode: fuzzy (the paper) or follow'),
        DeclareLaunchArgument('record', default_value='true',
                              description='start the recorder (rosbag2, MCAP storage)'),
        DeclareLaunchArgument('bag', default_value=time.strftime('bag-%Y%m%d-%H%M%S'),
                              description='bag folder the recorder creates (must not exist)'),
    ]


def node_parameters():
    """Return, per node, the parameters beside its params file (as the launcher sets them)."""
    return {
        'simulator': {'world': LaunchConfiguration('world')},
        'planner': {'variant': LaunchConfiguration('variant')},
        'fuzzy_controller': {'mode': LaunchConfiguration('mode')},
        'pid_controller': {},
        'recorder': {'output': LaunchConfiguration('bag')},
    }


def generate_launch_description():
    """Return the launch description: the arguments and the five nodes."""
    config = os.path.join(get_package_share_directory(PACKAGE), 'config')
    extra = node_parameters()
    nodes = []
    for name, sim_time in NODES.items():
        nodes.append(Node(
            package=PACKAGE, executable=name, name=name, output='screen',
            parameters=[os.path.join(config, f'{name}.yaml'),
                        {'use_sim_time': sim_time, **extra[name]}],
            remappings=REMAPPINGS[name],
            condition=IfCondition(LaunchConfiguration('record')) if name == 'recorder' else None,
        ))
    return LaunchDescription(launch_arguments() + nodes)
