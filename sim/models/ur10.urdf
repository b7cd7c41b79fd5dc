<?xml version="1.0"?>
<!-- UR10 arm, written from the public UR10 parameters: standard DH (d1 = 0.1273, a2 = -0.612,
     a3 = -0.5723, d4 = 0.163941, d5 = 0.1157, d6 = 0.0922 m; alpha = [pi/2, 0, 0, pi/2, -pi/2, 0]),
     link masses, velocity and effort limits. Link i frame = DH frame i before its constant
     Tx(a_i) Rx(alpha_i) part, so joint i origin = Tx(a_(i-1)) Rx(alpha_(i-1)) Tz(d_i) and tool0 = DH frame 6.
     Collision geometry: one solid cylinder per link approximating the public link envelope
     (upper arm at the shoulder offset 0.220941 m, forearm at 0.220941 - 0.1719 m along the joint axes);
     inertias are those of these cylinders with the public masses, centre of mass at their centres. -->
<robot name="ur10">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0114333333" ixy="0" ixz="0" iyy="0.0114333333" iyz="0" izz="0.0162"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.1"/></geometry>
    </collision>
  </link>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="7.778"/>
      <inertia ixx="0.0255215625" ixy="0" ixz="0" iyy="0.0255215625" iyz="0" izz="0.021875625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.15"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.15"/></geometry>
    </collision>
  </link>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.306 0 0.220941" rpy="0 0 0"/>
      <mass value="12.93"/>
      <inertia ixx="0.023274" ixy="0" ixz="0" iyy="0.41520816" iyz="0" izz="0.41520816"/>
    </inertial>
    <visual>
      <origin xyz="-0.306 0 0.220941" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.612"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.306 0 0.220941" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.612"/></geometry>
    </collision>
  </link>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.28615 0 0.049041" rpy="0 0 0"/>
      <mass value="3.87"/>
      <inertia ixx="0.0048375" ixy="0" ixz="0" iyy="0.108046301" iyz="0" izz="0.108046301"/>
    </inertial>
    <visual>
      <origin xyz="-0.28615 0 0.049041" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.5723"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.28615 0 0.049041" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.5723"/></geometry>
    </collision>
  </link>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.05785 0" rpy="0 0 0"/>
      <mass value="1.96"/>
      <inertia ixx="0.00317871003" ixy="0" ixz="0" iyy="0.0019845" iyz="0" izz="0.00317871003"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.05785 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1157"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 -0.05785 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1157"/></geometry>
    </collision>
  </link>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.0461 0" rpy="0 0 0"/>
      <mass value="1.96"/>
      <inertia ixx="0.00238072053" ixy="0" ixz="0" iyy="0.0019845" iyz="0" izz="0.00238072053"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0461 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.0922"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0.0461 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.0922"/></geometry>
    </collision>
  </link>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.202"/>
      <inertia ixx="0.0001174125" ixy="0" ixz="0" iyy="0.0001174125" iyz="0" izz="0.000204525"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.03"/></geometry>
    </collision>
  </link>
  <link name="tool0"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1273" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="2.0944" effort="330"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="2.0944" effort="330"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.612 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.1416" effort="150"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.5723 0 0.163941" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.1416" effort="56"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.1157 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.1416" effort="56"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0922 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.1416" effort="56"/>
  </joint>
  <joint name="wrist_3_to_tool0" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
