<!-- tenax office world: an L-shaped office of about 7 x 6 m, made by hand with MuJoCo's builtin
     textures only (a checker parquet with dark joints, a gradient wallpaper with flecks, checker
     panels) and none of tenax's procedural ones: a world unlike those the ground segmenter's
     training worlds are generated from, with a desk, a chair, a cabinet and a bin.
     Environment only: tenax adds the robot. Conventions: ground geoms are named floor*; the site
     "spawn" gives the start pose. -->
<mujoco model="tenax_office">
  <visual>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.4 0.4 0.4" specular="0 0 0"/>
    <map znear="0.002" zfar="50"/>
  </visual>
  <asset>
    <texture name="parquet" type="2d" builtin="checker" rgb1="0.55 0.35 0.2" rgb2="0.45 0.28 0.15" width="512" height="512" mark="edge" markrgb="0.3 0.2 0.1"/>
    <texture name="wallpaper" type="2d" builtin="gradient" rgb1="0.85 0.85 0.8" rgb2="0.5 0.55 0.6" width="512" height="512" mark="random" random="0.05" markrgb="0.2 0.2 0.2"/>
    <texture name="panel" type="2d" builtin="checker" rgb1="0.2 0.3 0.6" rgb2="0.8 0.8 0.75" width="256" height="256" mark="cross" markrgb="1 0 0"/>
    <material name="floor_mat" texture="parquet" texuniform="true" texrepeat="2 2"/>
    <material name="wall_mat" texture="wallpaper" texuniform="true" texrepeat="1 1"/>
    <material name="panel_mat" texture="panel" texuniform="true" texrepeat="3 3"/>
    <material name="desk_mat" rgba="0.9 0.9 0.9 1"/>
  </asset>
  <worldbody>
    <light name="l1" pos="0 0 3" dir="0 0 -1" diffuse="0.6 0.6 0.6" attenuation="1 0.05 0"/>
    <light name="l2" pos="3 2 3" dir="0 0 -1" diffuse="0.5 0.5 0.5" attenuation="1 0.05 0"/>
    <geom name="floor" type="plane" size="3.5 3 0.1" pos="1 0.5 0" material="floor_mat"/>
    <geom name="wall_n" type="box" pos="1 3.55 0.8" size="3.6 0.05 0.8" material="wall_mat"/>
    <geom name="wall_s" type="box" pos="1 -2.55 0.8" size="3.6 0.05 0.8" material="panel_mat"/>
    <geom name="wall_e" type="box" pos="4.55 0.5 0.8" size="0.05 3.0 0.8" material="wall_mat"/>
    <geom name="wall_w" type="box" pos="-2.55 0.5 0.8" size="0.05 3.0 0.8" material="panel_mat"/>
    <geom name="block_ne" type="box" pos="3.3 2.6 0.8" size="1.2 0.9 0.8" material="wall_mat"/>
    <geom name="desk" type="box" pos="0.0 1.8 0.37" size="0.7 0.35 0.37" material="desk_mat"/>
    <geom name="chair_1" type="cylinder" pos="1.5 -0.5 0.25" size="0.22 0.25" material="panel_mat"/>
    <geom name="cabinet" type="box" pos="-1.8 -1.8 0.5" size="0.4 0.3 0.5" material="desk_mat"/>
    <geom name="bin" type="cylinder" pos="3.6 -1.6 0.2" size="0.18 0.2" rgba="0.1 0.1 0.1 1"/>
    <site name="spawn" pos="0.5 -1.0 0" euler="0 0 90"/>
  </worldbody>
</mujoco>
