<!-- The world the PUMA 560 stands in: floor, light, look. The arm, its tool
     and the scene's objects are added to it in code from sim/puma560.toml
     (cosmos_lang.plant.arm_spec, cosmos_lang.plant.scene). Gravity, the
     timestep and the integrator come from sim/puma560.toml too.
     Every geom of this file is environment: the code gives it the
     environment's collision class (cosmos_lang.plant.geoms). -->
<mujoco model="cosmos-world">
  <compiler angle="radian" autolimits="true"/>
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6" specular="0.1 0.1 0.1"/>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512"
             rgb1="0.82 0.84 0.86" rgb2="0.72 0.74 0.77"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance="0.05"/>
  </asset>
  <worldbody>
    <light name="key" pos="1.5 -1.5 3" dir="-0.4 0.4 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.05" material="floor"/>
  </worldbody>
</mujoco>
