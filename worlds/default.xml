<!-- tenax default world: an indoor lab of 8 x 6 m with textured floor and walls and several
     cylinder and box obstacles (after the paper's Fig. 9). Environment only: tenax adds the robot.
     Conventions: ground geoms are named floor*; the site "spawn" gives the start pose;
     textures named gen_<kind>_<seed> are filled by tenax's procedural generator. -->
<mujoco model="tenax_default_lab">
  <visual>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.35 0.35 0.35" specular="0 0 0"/>
    <map znear="0.002" zfar="50"/>
  </visual>
  <asset>
    <texture name="gen_tiles_11" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_poster_21" type="2d" builtin="flat" width="1024" height="512"/>
    <texture name="gen_noise_22" type="2d" builtin="flat" width="1024" height="512"/>
    <texture name="gen_wood_31" type="2d" builtin="flat" width="512" height="512"/>
    <texture name="gen_poster_41" type="2d" builtin="flat" width="512" height="512"/>
    <texture name="gen_carpet_51" type="2d" builtin="flat" width="512" height="512"/>
    <material name="floor_mat" texture="gen_tiles_11" texuniform="true" texrepeat="0.7 0.7"/>
    <material name="wall_a" texture="gen_poster_21" texuniform="true" texrepeat="0.8 0.8"/>
    <material name="wall_b" texture="gen_noise_22" texuniform="true" texrepeat="0.8 0.8"/>
    <material name="wood" texture="gen_wood_31" texuniform="true" texrepeat="1.5 1.5"/>
    <material name="poster" texture="gen_poster_41" texuniform="true" texrepeat="2 2"/>
    <material name="carpet" texture="gen_carpet_51" texuniform="true" texrepeat="2 2"/>
  </asset>
  <worldbody>
    <light name="ceiling_a" pos="-2 0 3.0" dir="0 0 -1" directional="false" diffuse="0.6 0.6 0.6" attenuation="1 0.05 0"/>
    <light name="ceiling_b" pos="2 0 3.0" dir="0 0 -1" directional="false" diffuse="0.6 0.6 0.6" attenuation="1 0.05 0"/>
    <geom name="floor" type="plane" size="4 3 0.1" material="floor_mat"/>
    <geom name="wall_north" type="box" pos="0 3.05 0.75" size="4.1 0.05 0.75" material="wall_a"/>
    <geom name="wall_south" type="box" pos="0 -3.05 0.75" size="4.1 0.05 0.75" material="wall_b"/>
    <geom name="wall_east" type="box" pos="4.05 0 0.75" size="0.05 3.0 0.75" material="wall_a"/>
    <geom name="wall_west" type="box" pos="-4.05 0 0.75" size="0.05 3.0 0.75" material="wall_b"/>
    <geom name="pillar_1" type="cylinder" pos="-2.0 1.2 0.5" size="0.25 0.5" material="wood"/>
    <geom name="pillar_2" type="cylinder" pos="1.5 -1.5 0.5" size="0.2 0.5" material="poster"/>
    <geom name="pillar_3" type="cylinder" pos="2.6 1.4 0.4" size="0.3 0.4" material="carpet"/>
    <geom name="crate_1" type="box" pos="-1.8 -1.6 0.3" size="0.35 0.3 0.3" euler="0 0 20" material="wood"/>
    <geom name="crate_2" type="box" pos="0.6 1.3 0.4" size="0.4 0.25 0.4" material="poster"/>
    <geom name="crate_3" type="box" pos="3.2 -0.8 0.25" size="0.3 0.3 0.25" euler="0 0 -30" material="carpet"/>
    <site name="spawn" pos="-0.5 -0.2 0" euler="0 0 10"/>
  </worldbody>
</mujoco>
