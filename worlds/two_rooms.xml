<!-- tenax two-room world: two 5 m x 5 m rooms joined by a 1.2 m doorway, furniture in both.
     Environment only: tenax adds the robot. -->
<mujoco model="tenax_two_rooms">
  <visual>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.35 0.35 0.35" specular="0 0 0"/>
    <map znear="0.002" zfar="50"/>
  </visual>
  <asset>
    <texture name="gen_carpet_13" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_14" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_poster_25" type="2d" builtin="flat" width="1024" height="512"/>
    <texture name="gen_noise_26" type="2d" builtin="flat" width="1024" height="512"/>
    <texture name="gen_wood_36" type="2d" builtin="flat" width="512" height="512"/>
    <texture name="gen_poster_37" type="2d" builtin="flat" width="512" height="512"/>
    <material name="floor_left" texture="gen_carpet_13" texuniform="true" texrepeat="0.8 0.8"/>
    <material name="floor_right" texture="gen_tiles_14" texuniform="true" texrepeat="0.7 0.7"/>
    <material name="wall_a" texture="gen_poster_25" texuniform="true" texrepeat="0.8 0.8"/>
    <material name="wall_b" texture="gen_noise_26" texuniform="true" texrepeat="0.8 0.8"/>
    <material name="wood" texture="gen_wood_36" texuniform="true" texrepeat="1.5 1.5"/>
    <material name="poster" texture="gen_poster_37" texuniform="true" texrepeat="2 2"/>
  </asset>
  <worldbody>
    <light name="room_left" pos="-2.5 0 2.8" dir="0 0 -1" diffuse="0.6 0.58 0.55" attenuation="1 0.05 0"/>
    <light name="room_right" pos="2.5 0 2.8" dir="0 0 -1" diffuse="0.55 0.58 0.6" attenuation="1 0.05 0"/>
    <geom name="floor_left" type="plane" pos="-2.5 0 0" size="2.5 2.5 0.1" material="floor_left"/>
    <geom name="floor_right" type="plane" pos="2.5 0 0" size="2.5 2.5 0.1" material="floor_right"/>
    <geom name="wall_north" type="box" pos="0 2.55 0.75" size="5.1 0.05 0.75" material="wall_a"/>
    <geom name="wall_south" type="box" pos="0 -2.55 0.75" size="5.1 0.05 0.75" material="wall_b"/>
    <geom name="wall_west" type="box" pos="-5.05 0 0.75" size="0.05 2.5 0.75" material="wall_a"/>
    <geom name="wall_east" type="box" pos="5.05 0 0.75" size="0.05 2.5 0.75" material="wall_b"/>
    <!-- the dividing wall at x = 0 with a doorway for y in [-0.1, 1.1] -->
    <geom name="divider_south" type="box" pos="0 -1.3 0.75" size="0.05 1.2 0.75" material="wall_b"/>
    <geom name="divider_north" type="box" pos="0 1.8 0.75" size="0.05 0.7 0.75" material="wall_a"/>
    <geom name="table" type="box" pos="-3.3 1.4 0.35" size="0.5 0.35 0.35" material="wood"/>
    <geom name="stool" type="cylinder" pos="-1.6 -1.3 0.25" size="0.22 0.25" material="poster"/>
    <geom name="cabinet" type="box" pos="3.6 -1.6 0.45" size="0.35 0.45 0.45" euler="0 0 10" material="wood"/>
    <geom name="column" type="cylinder" pos="2.2 1.2 0.5" size="0.28 0.5" material="poster"/>
    <site name="spawn" pos="-3 -0.5 0" euler="0 0 20"/>
  </worldbody>
</mujoco>
