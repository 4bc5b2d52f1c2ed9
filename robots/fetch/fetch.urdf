<?xml version="1.0"?>
<!-- Fetch, written for migu: the published Fetch kinematics (joint origins, axes and
     limits) with primitive collision geometry (boxes, cylinders, capsules, spheres) sized
     by the project to each link. No meshes. Regenerate: python3 robots/fetch/make_urdf.py -->
<robot name="fetch">
  <link name="base_link">
    <collision><origin xyz="0 0 0.1795" rpy="0 0 0"/><geometry><cylinder radius="0.288" length="0.359"/></geometry></collision>
  </link>
  <link name="r_wheel_link">
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.0613" length="0.0380"/></geometry></collision>
  </link>
  <link name="l_wheel_link">
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.0613" length="0.0380"/></geometry></collision>
  </link>
  <link name="torso_lift_link">
    <collision><origin xyz="-0.10 0 0.30" rpy="0 0 0"/><geometry><box size="0.26 0.32 0.58"/></geometry></collision>
    <collision><origin xyz="0.08 0 0.24" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <link name="head_pan_link">
    <collision><origin xyz="0 0 0.055" rpy="0 0 0"/><geometry><cylinder radius="0.143" length="0.116"/></geometry></collision>
    <collision><origin xyz="0.145 0 0.058" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.145 -0.0425 0.058" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.145 0.0425 0.058" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.145 0.085 0.058" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.145 -0.085 0.058" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.0625 -0.115 0.03" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.088 -0.115 0.03" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.1135 -0.115 0.03" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.139 -0.115 0.03" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.0625 -0.115 0.085" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.088 -0.115 0.085" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.1135 -0.115 0.085" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.139 -0.115 0.085" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.16 -0.115 0.075" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.168 -0.115 0.0575" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.16 -0.115 0.04" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.0625 0.115 0.03" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.088 0.115 0.03" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.1135 0.115 0.03" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.139 0.115 0.03" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.0625 0.115 0.085" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.088 0.115 0.085" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.1135 0.115 0.085" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.139 0.115 0.085" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.16 0.115 0.075" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.168 0.115 0.0575" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision><origin xyz="0.16 0.115 0.04" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <link name="head_tilt_link"/>
  <link name="shoulder_pan_link">
    <collision><origin xyz="0.06 0 0" rpy="0 1.5707963267948966 0"/><geometry><capsule radius="0.055" length="0.12"/></geometry></collision>
    <collision><origin xyz="0 0 0.06" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
  </link>
  <link name="shoulder_lift_link">
    <collision><origin xyz="-0.01 0.00925 0" rpy="0 0 0"/><geometry><box size="0.10 0.1225 0.12"/></geometry></collision>
    <collision><origin xyz="0.066 0 0" rpy="0 1.5707963267948966 0"/><geometry><capsule radius="0.06" length="0.092"/></geometry></collision>
  </link>
  <link name="upperarm_roll_link">
    <collision><origin xyz="0.0665 0 0" rpy="0 1.5707963267948966 0"/><geometry><capsule radius="0.052" length="0.133"/></geometry></collision>
  </link>
  <link name="elbow_flex_link">
    <collision><origin xyz="0.07 0 0" rpy="0 1.5707963267948966 0"/><geometry><capsule radius="0.052" length="0.14"/></geometry></collision>
  </link>
  <link name="forearm_roll_link">
    <collision><origin xyz="0.035 0 0" rpy="0 1.5707963267948966 0"/><geometry><capsule radius="0.052" length="0.07"/></geometry></collision>
  </link>
  <link name="wrist_flex_link">
    <collision><origin xyz="0.03 0 0" rpy="0 1.5707963267948966 0"/><geometry><capsule radius="0.055" length="0.06"/></geometry></collision>
  </link>
  <link name="wrist_roll_link">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.055"/></geometry></collision>
  </link>
  <link name="gripper_link">
    <collision><origin xyz="-0.085 0 0" rpy="0 0 0"/><geometry><box size="0.13 0.13 0.10"/></geometry></collision>
  </link>
  <link name="r_gripper_finger_link">
    <collision><origin xyz="0 -0.008 0" rpy="0 0 0"/><geometry><box size="0.058 0.014 0.030"/></geometry></collision>
  </link>
  <link name="l_gripper_finger_link">
    <collision><origin xyz="0 0.008 0" rpy="0 0 0"/><geometry><box size="0.058 0.014 0.030"/></geometry></collision>
  </link>
  <link name="bellows_link"/>
  <link name="bellows_link2"/>
  <link name="estop_link"/>
  <link name="laser_link"/>
  <link name="torso_fixed_link">
    <collision><origin xyz="-0.10 0 0.21" rpy="0 0 0"/><geometry><box size="0.22 0.32 0.50"/></geometry></collision>
  </link>
  <link name="head_camera_link"/>
  <link name="head_camera_rgb_frame"/>
  <link name="head_camera_rgb_optical_frame"/>
  <link name="head_camera_depth_frame"/>
  <link name="head_camera_depth_optical_frame"/>
  <joint name="r_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="r_wheel_link"/>
    <origin xyz="0.0012914 -0.18738 0.055325" rpy="-6.123E-17 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8.85" velocity="17.4"/>
  </joint>
  <joint name="l_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="l_wheel_link"/>
    <origin xyz="0.0012914 0.18738 0.055325" rpy="-6.123E-17 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8.85" velocity="17.4"/>
  </joint>
  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base_link"/><child link="torso_lift_link"/>
    <origin xyz="-0.086875 0 0.37743" rpy="-6.123E-17 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.38615" effort="450.0" velocity="0.1"/>
  </joint>
  <joint name="head_pan_joint" type="revolute">
    <parent link="torso_lift_link"/><child link="head_pan_link"/>
    <origin xyz="0.053125 0 0.603001417713939" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" effort="0.32" velocity="1.57"/>
  </joint>
  <joint name="head_tilt_joint" type="revolute">
    <parent link="head_pan_link"/><child link="head_tilt_link"/>
    <origin xyz="0.14253 0 0.057999" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.76" upper="1.45" effort="0.68" velocity="1.57"/>
  </joint>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/><child link="shoulder_pan_link"/>
    <origin xyz="0.119525 0 0.34858" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6056" upper="1.6056" effort="33.82" velocity="1.256"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_pan_link"/><child link="shoulder_lift_link"/>
    <origin xyz="0.117 0 0.0599999999999999" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.221" upper="1.518" effort="131.76" velocity="1.454"/>
  </joint>
  <joint name="upperarm_roll_joint" type="continuous">
    <parent link="shoulder_lift_link"/><child link="upperarm_roll_link"/>
    <origin xyz="0.219 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="76.94" velocity="1.571"/>
  </joint>
  <joint name="elbow_flex_joint" type="revolute">
    <parent link="upperarm_roll_link"/><child link="elbow_flex_link"/>
    <origin xyz="0.133 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.251" upper="2.251" effort="66.18" velocity="1.521"/>
  </joint>
  <joint name="forearm_roll_joint" type="continuous">
    <parent link="elbow_flex_link"/><child link="forearm_roll_link"/>
    <origin xyz="0.197 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="29.35" velocity="1.571"/>
  </joint>
  <joint name="wrist_flex_joint" type="revolute">
    <parent link="forearm_roll_link"/><child link="wrist_flex_link"/>
    <origin xyz="0.1245 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.16" upper="2.16" effort="25.7" velocity="2.268"/>
  </joint>
  <joint name="wrist_roll_joint" type="continuous">
    <parent link="wrist_flex_link"/><child link="wrist_roll_link"/>
    <origin xyz="0.1385 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="7.36" velocity="2.268"/>
  </joint>
  <joint name="gripper_axis" type="fixed">
    <parent link="wrist_roll_link"/><child link="gripper_link"/>
    <origin xyz="0.16645 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="r_gripper_finger_joint" type="prismatic">
    <parent link="gripper_link"/><child link="r_gripper_finger_link"/>
    <origin xyz="0 0.015425 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.05" effort="60" velocity="0.05"/>
  </joint>
  <joint name="l_gripper_finger_joint" type="prismatic">
    <parent link="gripper_link"/><child link="l_gripper_finger_link"/>
    <origin xyz="0 -0.015425 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.05" effort="60" velocity="0.05"/>
  </joint>
  <joint name="bellows_joint" type="prismatic">
    <parent link="torso_lift_link"/><child link="bellows_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.4" effort="5.0" velocity="0.1"/>
  </joint>
  <joint name="bellows_joint2" type="fixed">
    <parent link="torso_lift_link"/><child link="bellows_link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="estop_joint" type="fixed">
    <parent link="base_link"/><child link="estop_link"/>
    <origin xyz="-0.12465 0.23892 0.31127" rpy="1.5708 0 0"/>
  </joint>
  <joint name="laser_joint" type="fixed">
    <parent link="base_link"/><child link="laser_link"/>
    <origin xyz="0.235 0 0.2878" rpy="3.14159265359 0 0"/>
  </joint>
  <joint name="torso_fixed_joint" type="fixed">
    <parent link="base_link"/><child link="torso_fixed_link"/>
    <origin xyz="-0.086875 0 0.377425" rpy="-6.12303176911189E-17 0 0"/>
  </joint>
  <joint name="head_camera_joint" type="fixed">
    <parent link="head_tilt_link"/><child link="head_camera_link"/>
    <origin xyz="0.055 0 0.0225" rpy="0 0 0"/>
  </joint>
  <joint name="head_camera_rgb_joint" type="fixed">
    <parent link="head_camera_link"/><child link="head_camera_rgb_frame"/>
    <origin xyz="0 0.02 0" rpy="0 0 0"/>
  </joint>
  <joint name="head_camera_rgb_optical_joint" type="fixed">
    <parent link="head_camera_rgb_frame"/><child link="head_camera_rgb_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 -1.57079632679"/>
  </joint>
  <joint name="head_camera_depth_joint" type="fixed">
    <parent link="head_camera_link"/><child link="head_camera_depth_frame"/>
    <origin xyz="0 0.045 0" rpy="0 0 0"/>
  </joint>
  <joint name="head_camera_depth_optical_joint" type="fixed">
    <parent link="head_camera_depth_frame"/><child link="head_camera_depth_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 -1.57079632679"/>
  </joint>
</robot>
