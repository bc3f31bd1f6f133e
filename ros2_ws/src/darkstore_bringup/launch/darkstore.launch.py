# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Bring up the darkstore graph: slotting -> sim -> picker (managed), the recorder, the manager.

``ros2 launch darkstore_bringup darkstore.launch.py [namespace:=store1] [policy:=optimal]
[layout_file:=/path/layout.json] [record:=true] [bag_path:=bags/run1] [robots:=4]
[planner:=pibt] [planner_model_path:=run/model.onnx] [planner_seed:=3]
[planner_deterministic:=false] [planner_shield:=pibt] [planner_lookahead:=16]
[planner_rollouts:=16] [planner_orders:=64] [use_sim_time:=true] [publish_clock:=true]``.
With ``robots`` above 1 the fleet sim (robots ``robot_0`` … in their own namespaces, the
fleet planner) and the fleet dispatcher replace the sim and the picker; ``policy:=ppo`` then
means the learned fleet policy (``planner:=mappo``), and a single-robot policy such as a
router is refused with the reason
(:func:`darkstore_picker.fleet_policy.launch_overrides`). The ``planner_*`` arguments are the
fleet sim's planner options (``mappo`` takes six, ``prioritized_orders`` ``planner_orders``
and ``planner_seed``); left empty, the
parameter file's values stand.
(``darkstore launch`` does the same from the same parameter file where
``ros2 launch`` is not installed.)
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode, Node

from darkstore_picker.fleet_policy import launch_overrides, time_overrides
from darkstore_sim.planner_plugins import PLANNER_OPTIONS


def generate_launch_description() -> LaunchDescription:
    """Return the bring-up of the whole graph."""
    share = get_package_share_directory('darkstore_bringup')
    args = [
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the graph (one per robot or store)'),
        DeclareLaunchArgument('params_file',
                              default_value=os.path.join(share, 'config', 'darkstore.yaml'),
                              description='parameter file of every node'),
        DeclareLaunchArgument('policy', default_value='',
                              description="picker policy: ppo, ppo_sampled, ppo_masked, "
                                          'dagger, dagger_sampled, distance_rule or a '
                                          "router name ('' = the params_file value, ppo); "
                                          'with robots > 1, ppo is the learned fleet '
                                          'policy (planner mappo)'),
        DeclareLaunchArgument('layout_file', default_value='',
                              description="ready layout.json for the slotting node ('' = slot)"),
        DeclareLaunchArgument('record', default_value='true',
                              description='start the recorder node'),
        DeclareLaunchArgument('bag_path', default_value='',
                              description="bag folder ('' = bags/darkstore_<time>)"),
        DeclareLaunchArgument('robots', default_value='1',
                              description='robots in the store; above 1 runs the fleet sim '
                                          'and the fleet dispatcher'),
        DeclareLaunchArgument('planner', default_value='',
                              description='fleet planner (robots > 1): pibt, prioritized, '
                                          "independent, or mappo (the learned fleet policy); "
                                          "'' = the params_file value (pibt)"),
        DeclareLaunchArgument('use_sim_time', default_value='',
                              description="every node on /clock's time (sim time); '' = "
                                          'the params_file values (wall time)'),
        DeclareLaunchArgument('publish_clock', default_value='',
                              description='the sim node owns /clock (robots = 1 only; '
                                          'real_time_factor in the params_file); '
                                          "'' = the params_file value"),
    ]
    args += [DeclareLaunchArgument(opt.parameter, default_value='',
                                   description=f"fleet sim (robots > 1): {opt.description}; "
                                               "'' = the params_file value")
             for opt in PLANNER_OPTIONS]
    return LaunchDescription(args + [OpaqueFunction(function=_nodes)])


def _nodes(context, *_args, **_kwargs) -> list:
    """Return the nodes of one robot (sim, picker) or of a fleet (fleet sim, dispatcher)."""
    ns = LaunchConfiguration('namespace')
    params = LaunchConfiguration('params_file')
    robots = int(LaunchConfiguration('robots').perform(context))
    # one rule with `darkstore launch` and `darkstore demo` (ValueError with the reason)
    over = launch_overrides(
        robots, LaunchConfiguration('policy').perform(context),
        LaunchConfiguration('planner').perform(context),
        {opt.name: LaunchConfiguration(opt.parameter).perform(context)
         for opt in PLANNER_OPTIONS})
    names = (['recorder_node', 'slotting_node', 'lifecycle_manager']
             + (['sim_node', 'picker_node'] if robots == 1
                else ['fleet_sim_node', 'fleet_dispatcher_node']))
    timing = time_overrides(robots, names, LaunchConfiguration('use_sim_time').perform(context),
                            LaunchConfiguration('publish_clock').perform(context))
    for name, values in timing.items():
        over.setdefault(name, {}).update(values)
    nodes = [
        # The recorder first, so it hears everything; it outlives the others on Ctrl-C.
        Node(package='darkstore_bag', executable='recorder_node', namespace=ns,
             parameters=[params, {'bag_path': LaunchConfiguration('bag_path')},
                         over.get('recorder_node', {})],
             condition=IfCondition(LaunchConfiguration('record')), output='screen'),
        LifecycleNode(package='darkstore_slotting', executable='slotting_node',
                      name='slotting_node', namespace=ns,
                      parameters=[params, {'layout_file': LaunchConfiguration('layout_file')},
                                  over.get('slotting_node', {})],
                      output='screen'),
    ]
    if robots == 1:
        managed = ['slotting_node', 'sim_node', 'picker_node']
        nodes += [
            LifecycleNode(package='darkstore_sim', executable='sim_node', name='sim_node',
                          namespace=ns, parameters=[params, over.get('sim_node', {})],
                          output='screen'),
            LifecycleNode(package='darkstore_picker', executable='picker_node',
                          name='picker_node', namespace=ns,
                          parameters=[params, over.get('picker_node', {})],
                          output='screen'),
        ]
    else:
        managed = ['slotting_node', 'fleet_sim_node']
        fleet = {'robot_count': robots}
        nodes += [
            LifecycleNode(package='darkstore_sim', executable='fleet_sim_node',
                          name='fleet_sim_node', namespace=ns,
                          parameters=[params, fleet, over.get('fleet_sim_node', {})],
                          output='screen'),
            Node(package='darkstore_picker', executable='fleet_dispatcher_node', namespace=ns,
                 parameters=[params, fleet, over.get('fleet_dispatcher_node', {})],
                 output='screen'),
        ]
    # The lifecycle manager configures, then activates the managed nodes in order.
    nodes.append(Node(package='darkstore_sim', executable='lifecycle_manager', namespace=ns,
                      parameters=[params, {'node_names': managed},
                                  over.get('lifecycle_manager', {})], output='screen'))
    return nodes
