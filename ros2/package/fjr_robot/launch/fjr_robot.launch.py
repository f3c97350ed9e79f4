"""Brings up the fjr robot under ros2_control (docs/ros2.md, "The ROS 2 package"; untested
here: Debian 12 has no ROS 2). In the namespace `namespace` (default fjr): robot_state_publisher
with urdf/fjr_robot.urdf, the controller manager with ros2/package/fjr_robot/config/controllers.yaml, and the spawners
of joint_state_broadcaster and effort_controller. Then fjr's topics are
/<namespace>/joint_states and /<namespace>/effort_controller/commands.

    ros2 launch fjr_robot fjr_robot.launch.py namespace:=fjr
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    share = get_package_share_directory("fjr_robot")
    with open(os.path.join(share, "urdf", "fjr_robot.urdf")) as f:
        robot_description = f.read()
    controllers = os.path.join(share, "config", "controllers.yaml")
    ns = LaunchConfiguration("namespace")
    return LaunchDescription([
        DeclareLaunchArgument("namespace", default_value="fjr",
                              description="ROS 2 namespace of the robot's topics"),
        Node(package="robot_state_publisher", executable="robot_state_publisher", namespace=ns,
             parameters=[{"robot_description": robot_description}]),
        Node(package="controller_manager", executable="ros2_control_node", namespace=ns,
             parameters=[{"robot_description": robot_description}, controllers]),
        Node(package="controller_manager", executable="spawner", namespace=ns,
             arguments=["joint_state_broadcaster", "--controller-manager", "controller_manager"]),
        Node(package="controller_manager", executable="spawner", namespace=ns,
             arguments=["effort_controller", "--controller-manager", "controller_manager"]),
    ])
