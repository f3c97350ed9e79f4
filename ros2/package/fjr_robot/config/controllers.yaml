# ros2_control controllers of the fjr robot (docs/ros2.md, "The ROS 2 package"): the joint state
# broadcaster publishes <ns>/joint_states, the effort forward command controller takes
# <ns>/effort_controller/commands (std_msgs/Float64MultiArray, one value: the motor effort u),
# the topics fjr's mirror uses. "/**" matches the node in any namespace (the launch file puts
# it in /fjr). Untested here: no ROS 2 on Debian 12.
/**/controller_manager:
  ros__parameters:
    update_rate: 1000  # Hz: the paper's communication step h = 1 ms

    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster

    effort_controller:
      type: effort_controllers/JointGroupEffortController

/**/effort_controller:
  ros__parameters:
    joints:
      - motor
