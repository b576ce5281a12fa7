<!-- tenax corridor world: a 14 m x 2 m corridor with an L-shaped turn into a 6 m x 2 m leg and a few
     boxes along the walls. Environment only: tenax adds the robot. -->
<mujoco model="tenax_corridor">
  <visual>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.35 0.35 0.35" specular="0 0 0"/>
    <map znear="0.002" zfar="50"/>
  </visual>
  <asset>
    <texture name="gen_wood_12" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_noise_23" type="2d" builtin="flat" width="1024" height="512"/>
    <texture name="gen_poster_24" type="2d" builtin="flat" width="1024" height="512"/>
    <texture name="gen_carpet_35" type="2d" builtin="flat" width="512" height="512"/>
    <material name="floor_mat" texture="gen_wood_12" texuniform="true" texrepeat="0.8 0.8"/>
    <material name="wall_a" texture="gen_noise_23" texuniform="true" texrepeat="0.8 0.8"/>
    <material name="wall_b" texture="gen_poster_24" texuniform="true" texrepeat="0.8 0.8"/>
    <material name="box" texture="gen_carpet_35" texuniform="true" texrepeat="2 2"/>
  </asset>
  <worldbody>
    <light name="lamp_a" pos="-4 0 2.6" dir="0 0 -1" diffuse="0.55 0.55 0.5" attenuation="1 0.05 0"/>
    <light name="lamp_b" pos="4 0 2.6" dir="0 0 -1" diffuse="0.55 0.55 0.5" attenuation="1 0.05 0"/>
    <light name="lamp_c" pos="6 3 2.6" dir="0 0 -1" diffuse="0.5 0.5 0.55" attenuation="1 0.05 0"/>
    <!-- main leg along x from -7 to 7, y in [-1, 1]; second leg along y at x in [5, 7], y in [1, 7] -->
    <geom name="floor_main" type="plane" pos="0 0 0" size="7 1 0.1" material="floor_mat"/>
    <geom name="floor_leg" type="plane" pos="6 4 0" size="1 3 0.1" material="floor_mat"/>
    <geom name="wall_south" type="box" pos="0 -1.05 0.75" size="7.1 0.05 0.75" material="wall_a"/>
    <geom name="wall_north_a" type="box" pos="-1 1.05 0.75" size="6.1 0.05 0.75" material="wall_b"/>
    <geom name="wall_west" type="box" pos="-7.05 0 0.75" size="0.05 1.0 0.75" material="wall_a"/>
    <geom name="wall_east" type="box" pos="7.05 3 0.75" size="0.05 4.1 0.75" material="wall_b"/>
    <geom name="wall_leg_west" type="box" pos="4.95 4.05 0.75" size="0.05 2.95 0.75" material="wall_a"/>
    <geom name="wall_leg_north" type="box" pos="6 7.05 0.75" size="1.1 0.05 0.75" material="wall_b"/>
    <geom name="box_1" type="box" pos="-4.5 -0.75 0.25" size="0.25 0.2 0.25" material="box"/>
    <geom name="box_2" type="box" pos="-1.0 0.72 0.3" size="0.3 0.22 0.3" material="box"/>
    <geom name="box_3" type="box" pos="2.5 -0.7 0.2" size="0.2 0.25 0.2" euler="0 0 15" material="box"/>
    <geom name="bin_1" type="cylinder" pos="6.6 5.0 0.3" size="0.2 0.3" material="box"/>
    <site name="spawn" pos="-6 0 0" euler="0 0 0"/>
  </worldbody>
</mujoco>
