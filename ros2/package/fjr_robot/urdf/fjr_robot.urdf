<?xml version="1.0"?>
<!-- The single-link flexible-joint robot of fjr (docs/ros2.md, "The ROS 2 package"), with the
     parameters of scenarios/paper_r10.yaml (the paper's robot):
       I   = 0.031 kg m^2  link inertia about the joint axis
       Jm  = 0.004 kg m^2  motor (rotor) inertia about its axis
       Mgl = 0.8 N m       the link's gravity torque at 90 degrees
       k   = 31 N m/rad    the joint's spring between motor and link
     Two revolute joints about the same horizontal axis (y), both children of the base:
       link  (position x1, velocity x2): the link, hanging down at 0 (the paper's q1 = 0 is the
             stable rest, gravity torque -Mgl sin q1);
       motor (position x3, velocity x4): the rotor, which takes the effort command u.
     The link's mass sits at l = 0.2 m from the axis: m = Mgl / (g l) = 0.40788649 kg with
     g = 9.80665 m/s^2, and its inertia about its centre of mass is I - m l^2 = 0.01468454 kg m^2,
     so that it is I about the axis. A URDF cannot couple two joints: the spring k is a
     parameter of the ros2_control hardware below, for a simulator or a driver that models it. -->
<robot name="fjr_robot">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>

  <link name="link_body">
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="0.4078864851911713"/>
      <inertia ixx="0.014684540592353145" ixy="0" ixz="0" iyy="0.014684540592353145" iyz="0"
               izz="0.0001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.2"/></geometry>
    </visual>
  </link>

  <link name="motor_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.03 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
    </visual>
  </link>

  <joint name="link" type="revolute">
    <parent link="base_link"/>
    <child link="link_body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="0" velocity="50"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="motor" type="revolute">
    <parent link="base_link"/>
    <child link="motor_rotor"/>
    <origin xyz="0 -0.05 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="100" velocity="50"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <!-- ros2_control: the motor takes an effort command; both joints report position and
       velocity, the motor also its effort (the link has no actuator; the joint state broadcaster
       reports NaN for an interface a joint does not have, as fjr's mirror does). The hardware
       plugin is ros2_control's mock system (it echoes the command, no dynamics): replace it by
       a simulator or the robot's driver; the parameters are the model's. -->
  <ros2_control name="fjr_robot" type="system">
    <hardware>
      <plugin>mock_components/GenericSystem</plugin>
      <param name="k">31.0</param>
      <param name="Mgl">0.8</param>
      <param name="I">0.031</param>
      <param name="Jm">0.004</param>
    </hardware>
    <joint name="link">
      <state_interface name="position"/>
      <state_interface name="velocity"/>
    </joint>
    <joint name="motor">
      <command_interface name="effort"/>
      <state_interface name="position"/>
      <state_interface name="velocity"/>
      <state_interface name="effort"/>
    </joint>
  </ros2_control>
</robot>
