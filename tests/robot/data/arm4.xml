<!-- The same kind of 4-joint test arm in MJCF (tests/robot/test_description.py): a jointless root
     body placed and turned 45 deg about z (the pose pinocchio#2782 drops), a joint anchor off its
     body's origin (j2), a welded body inside the chain (elbow_mount, merged into link2), joint
     armature, damping and friction loss, an unlimited hinge (j4), a visual-only geom and a
     position servo (both ignored). -->
<mujoco model="arm4_mjcf">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005"/>
  <default>
    <joint damping="0.2" armature="0.01"/>
  </default>
  <worldbody>
    <body name="base" pos="0.1 -0.05 0.2" quat="0.9238795325112867 0 0 0.3826834323650898">
      <inertial pos="0 0 0.05" mass="3" diaginertia="0.02 0.02 0.02"/>
      <geom type="cylinder" size="0.08 0.05" pos="0 0 0.05"/>
      <body name="link1" pos="0.02 -0.01 0.3" euler="0 0 0.3">
        <joint name="j1" axis="0 0 1" range="-2.9 2.9" actuatorfrcrange="-50 50" frictionloss="0.3"/>
        <inertial pos="0.01 0.02 0.05" quat="0.9 0.1 0.2 0.3" mass="2" diaginertia="0.011 0.012 0.009"/>
        <geom type="box" size="0.04 0.03 0.05" pos="0 0 0.05"/>
        <geom type="sphere" size="0.06" contype="0" conaffinity="0"/>
        <body name="link2" pos="0.05 0.04 0.1" euler="0.2 -0.1 0.4">
          <joint name="j2" axis="0 1 0" pos="0.01 0 0.02" range="-1.9 1.9" actuatorfrcrange="-40 40" armature="0.05"/>
          <inertial pos="0.15 0 0.01" mass="1.5" fullinertia="0.004 0.02 0.021 0 0.001 0"/>
          <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
          <body name="elbow_mount" pos="0.3 0.02 -0.03" euler="0 0.25 0">
            <inertial pos="0 0 0" mass="0.1" diaginertia="0.0001 0.0001 0.0001"/>
            <body name="link3">
              <joint name="j3" axis="1 0 0" range="-2.5 2.5" actuatorfrcrange="-20 20"/>
              <inertial pos="0.05 0.01 0.1" mass="0.8" diaginertia="0.003 0.003 0.001"/>
              <geom type="sphere" size="0.04" pos="0 0 0.1"/>
              <body name="link4" pos="0.01 -0.02 0.2" euler="0.3 0 0">
                <joint name="j4" axis="0.6 0 0.8"/>
                <inertial pos="0 0 0.03" mass="0.4" diaginertia="0.0005 0.0005 0.0003"/>
                <body name="tool0" pos="0 0.01 0.06" euler="0 0 1.0">
                  <inertial pos="0 0 0.01" mass="0.2" diaginertia="0.0001 0.0001 0.0001"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="servo1" joint="j1" kp="100"/>
  </actuator>
</mujoco>
