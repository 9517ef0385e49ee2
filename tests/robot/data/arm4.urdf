<?xml version="1.0"?>
<!-- A 4-joint test arm for tests/robot/test_description.py: offsets in x, y and z, joint axes about
     z, y, x and (0.6, 0, 0.8), turned joint origins, an inertia tensor with products, a fixed flange
     link with a mass (merged into link4), a continuous joint (j4), and meshes (skipped). -->
<robot name="arm4">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.05"/><mass value="3.0"/><inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.08" length="0.1"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0.02 -0.01 0.3" rpy="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="50" velocity="2.0"/>
    <dynamics damping="0.4" friction="0.3"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0.01 0.02 0.05" rpy="0.1 0.2 0.3"/><mass value="2.0"/>
      <inertia ixx="0.011" iyy="0.012" izz="0.009" ixy="0.001" ixz="-0.0005" iyz="0.0002"/></inertial>
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.08 0.06 0.1"/></geometry></collision>
    <visual><geometry><mesh filename="package://nowhere/link1.stl"/></geometry></visual>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.05 0.04 0.1" rpy="0.2 -0.1 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="1.9" effort="40" velocity="2.0"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0.15 0.0 0.01"/><mass value="1.5"/><inertia ixx="0.004" iyy="0.02" izz="0.021" ixy="0" ixz="0.001" iyz="0"/></inertial>
    <collision><origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.3"/></geometry></collision>
    <collision><geometry><mesh filename="package://nowhere/link2.stl"/></geometry></collision>
  </link>
  <joint name="j3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.3 0.02 -0.03" rpy="0 0.25 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="3.0"/>
  </joint>
  <link name="link3">
    <inertial><origin xyz="0.05 0.01 0.1"/><mass value="0.8"/><inertia ixx="0.003" iyy="0.003" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <joint name="j4" type="continuous">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0.01 -0.02 0.2" rpy="0.3 0 0"/><axis xyz="0.6 0 0.8"/>
  </joint>
  <link name="link4">
    <inertial><origin xyz="0 0 0.03"/><mass value="0.4"/><inertia ixx="0.0005" iyy="0.0005" izz="0.0003" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link4"/><child link="tool0"/>
    <origin xyz="0 0.01 0.06" rpy="0 0 1.0"/>
  </joint>
  <link name="tool0">
    <inertial><origin xyz="0 0 0.01"/><mass value="0.2"/><inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>
