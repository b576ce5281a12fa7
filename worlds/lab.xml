<!-- tenax lab world: the default world's room (8 x 6 m, the same obstacles and spawn) with
     surfaces that do not repeat: each wall is made of panels of about 2 m, each floor mat of
     1.33 x 1.2 m, each with its own generated texture shown once. In the default world two pairs
     of walls share one texture repeated every 1.25 m and the floor repeats every 1.43 m, so many
     places look exactly alike from the robot's camera; here no two places do (as in most real
     rooms), which separates what relocalisation can do from the default world's aliasing.
     Environment only: tenax adds the robot. Ground geoms are named floor*; the site "spawn" gives
     the start pose; textures named gen_<kind>_<seed> are filled by tenax's procedural generator. -->
<mujoco model="tenax_lab">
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
    <texture name="gen_tiles_101" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_102" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_103" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_104" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_105" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_106" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_107" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_108" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_109" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_110" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_111" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_112" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_113" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_114" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_115" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_116" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_117" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_118" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_119" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_120" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_121" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_122" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_123" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_124" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_125" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_126" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_127" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_128" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_129" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_tiles_130" type="2d" builtin="flat" width="1024" height="1024"/>
    <texture name="gen_poster_61" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_poster_62" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_poster_63" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_poster_64" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_noise_65" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_noise_66" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_noise_67" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_noise_68" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_poster_69" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_poster_70" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_poster_71" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_noise_72" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_noise_73" type="2d" builtin="flat" width="2048" height="1024"/>
    <texture name="gen_noise_74" type="2d" builtin="flat" width="2048" height="1024"/>
    <material name="floor_mat" texture="gen_tiles_11" texuniform="true" texrepeat="0.7 0.7"/>
    <material name="wall_a" texture="gen_poster_21" texuniform="true" texrepeat="0.8 0.8"/>
    <material name="wall_b" texture="gen_noise_22" texuniform="true" texrepeat="0.8 0.8"/>
    <material name="wood" texture="gen_wood_31" texuniform="true" texrepeat="1.5 1.5"/>
    <material name="poster" texture="gen_poster_41" texuniform="true" texrepeat="2 2"/>
    <material name="carpet" texture="gen_carpet_51" texuniform="true" texrepeat="2 2"/>
    <material name="floor_0_0" texture="gen_tiles_101" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_0_1" texture="gen_tiles_102" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_0_2" texture="gen_tiles_103" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_0_3" texture="gen_tiles_104" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_0_4" texture="gen_tiles_105" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_1_0" texture="gen_tiles_106" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_1_1" texture="gen_tiles_107" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_1_2" texture="gen_tiles_108" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_1_3" texture="gen_tiles_109" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_1_4" texture="gen_tiles_110" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_2_0" texture="gen_tiles_111" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_2_1" texture="gen_tiles_112" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_2_2" texture="gen_tiles_113" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_2_3" texture="gen_tiles_114" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_2_4" texture="gen_tiles_115" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_3_0" texture="gen_tiles_116" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_3_1" texture="gen_tiles_117" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_3_2" texture="gen_tiles_118" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_3_3" texture="gen_tiles_119" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_3_4" texture="gen_tiles_120" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_4_0" texture="gen_tiles_121" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_4_1" texture="gen_tiles_122" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_4_2" texture="gen_tiles_123" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_4_3" texture="gen_tiles_124" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_4_4" texture="gen_tiles_125" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_5_0" texture="gen_tiles_126" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_5_1" texture="gen_tiles_127" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_5_2" texture="gen_tiles_128" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_5_3" texture="gen_tiles_129" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="floor_5_4" texture="gen_tiles_130" texuniform="true" texrepeat="0.7500 0.8333"/>
    <material name="wall_north_0" texture="gen_poster_61" texuniform="true" texrepeat="0.4878 0.4878"/>
    <material name="wall_north_1" texture="gen_poster_62" texuniform="true" texrepeat="0.4878 0.4878"/>
    <material name="wall_north_2" texture="gen_poster_63" texuniform="true" texrepeat="0.4878 0.4878"/>
    <material name="wall_north_3" texture="gen_poster_64" texuniform="true" texrepeat="0.4878 0.4878"/>
    <material name="wall_south_0" texture="gen_noise_65" texuniform="true" texrepeat="0.4878 0.4878"/>
    <material name="wall_south_1" texture="gen_noise_66" texuniform="true" texrepeat="0.4878 0.4878"/>
    <material name="wall_south_2" texture="gen_noise_67" texuniform="true" texrepeat="0.4878 0.4878"/>
    <material name="wall_south_3" texture="gen_noise_68" texuniform="true" texrepeat="0.4878 0.4878"/>
    <material name="wall_east_0" texture="gen_poster_69" texuniform="true" texrepeat="0.5000 0.5000"/>
    <material name="wall_east_1" texture="gen_poster_70" texuniform="true" texrepeat="0.5000 0.5000"/>
    <material name="wall_east_2" texture="gen_poster_71" texuniform="true" texrepeat="0.5000 0.5000"/>
    <material name="wall_west_0" texture="gen_noise_72" texuniform="true" texrepeat="0.5000 0.5000"/>
    <material name="wall_west_1" texture="gen_noise_73" texuniform="true" texrepeat="0.5000 0.5000"/>
    <material name="wall_west_2" texture="gen_noise_74" texuniform="true" texrepeat="0.5000 0.5000"/>
  </asset>
  <worldbody>
    <light name="ceiling_a" pos="-2 0 3.0" dir="0 0 -1" directional="false" diffuse="0.6 0.6 0.6" attenuation="1 0.05 0"/>
    <light name="ceiling_b" pos="2 0 3.0" dir="0 0 -1" directional="false" diffuse="0.6 0.6 0.6" attenuation="1 0.05 0"/>
    <geom name="floor_0_0" type="box" pos="-3.333 -2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_0_0"/>
    <geom name="floor_0_1" type="box" pos="-3.333 -1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_0_1"/>
    <geom name="floor_0_2" type="box" pos="-3.333 0.000 -0.05" size="0.6667 0.6000 0.05" material="floor_0_2"/>
    <geom name="floor_0_3" type="box" pos="-3.333 1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_0_3"/>
    <geom name="floor_0_4" type="box" pos="-3.333 2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_0_4"/>
    <geom name="floor_1_0" type="box" pos="-2.000 -2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_1_0"/>
    <geom name="floor_1_1" type="box" pos="-2.000 -1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_1_1"/>
    <geom name="floor_1_2" type="box" pos="-2.000 0.000 -0.05" size="0.6667 0.6000 0.05" material="floor_1_2"/>
    <geom name="floor_1_3" type="box" pos="-2.000 1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_1_3"/>
    <geom name="floor_1_4" type="box" pos="-2.000 2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_1_4"/>
    <geom name="floor_2_0" type="box" pos="-0.667 -2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_2_0"/>
    <geom name="floor_2_1" type="box" pos="-0.667 -1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_2_1"/>
    <geom name="floor_2_2" type="box" pos="-0.667 0.000 -0.05" size="0.6667 0.6000 0.05" material="floor_2_2"/>
    <geom name="floor_2_3" type="box" pos="-0.667 1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_2_3"/>
    <geom name="floor_2_4" type="box" pos="-0.667 2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_2_4"/>
    <geom name="floor_3_0" type="box" pos="0.667 -2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_3_0"/>
    <geom name="floor_3_1" type="box" pos="0.667 -1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_3_1"/>
    <geom name="floor_3_2" type="box" pos="0.667 0.000 -0.05" size="0.6667 0.6000 0.05" material="floor_3_2"/>
    <geom name="floor_3_3" type="box" pos="0.667 1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_3_3"/>
    <geom name="floor_3_4" type="box" pos="0.667 2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_3_4"/>
    <geom name="floor_4_0" type="box" pos="2.000 -2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_4_0"/>
    <geom name="floor_4_1" type="box" pos="2.000 -1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_4_1"/>
    <geom name="floor_4_2" type="box" pos="2.000 0.000 -0.05" size="0.6667 0.6000 0.05" material="floor_4_2"/>
    <geom name="floor_4_3" type="box" pos="2.000 1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_4_3"/>
    <geom name="floor_4_4" type="box" pos="2.000 2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_4_4"/>
    <geom name="floor_5_0" type="box" pos="3.333 -2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_5_0"/>
    <geom name="floor_5_1" type="box" pos="3.333 -1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_5_1"/>
    <geom name="floor_5_2" type="box" pos="3.333 0.000 -0.05" size="0.6667 0.6000 0.05" material="floor_5_2"/>
    <geom name="floor_5_3" type="box" pos="3.333 1.200 -0.05" size="0.6667 0.6000 0.05" material="floor_5_3"/>
    <geom name="floor_5_4" type="box" pos="3.333 2.400 -0.05" size="0.6667 0.6000 0.05" material="floor_5_4"/>
    <geom name="wall_north_0" type="box" pos="-3.075 3.050 0.750" size="1.025 0.050 0.750" material="wall_north_0"/>
    <geom name="wall_north_1" type="box" pos="-1.025 3.050 0.750" size="1.025 0.050 0.750" material="wall_north_1"/>
    <geom name="wall_north_2" type="box" pos="1.025 3.050 0.750" size="1.025 0.050 0.750" material="wall_north_2"/>
    <geom name="wall_north_3" type="box" pos="3.075 3.050 0.750" size="1.025 0.050 0.750" material="wall_north_3"/>
    <geom name="wall_south_0" type="box" pos="-3.075 -3.050 0.750" size="1.025 0.050 0.750" material="wall_south_0"/>
    <geom name="wall_south_1" type="box" pos="-1.025 -3.050 0.750" size="1.025 0.050 0.750" material="wall_south_1"/>
    <geom name="wall_south_2" type="box" pos="1.025 -3.050 0.750" size="1.025 0.050 0.750" material="wall_south_2"/>
    <geom name="wall_south_3" type="box" pos="3.075 -3.050 0.750" size="1.025 0.050 0.750" material="wall_south_3"/>
    <geom name="wall_east_0" type="box" pos="4.050 -2.000 0.750" size="0.050 1.000 0.750" material="wall_east_0"/>
    <geom name="wall_east_1" type="box" pos="4.050 0.000 0.750" size="0.050 1.000 0.750" material="wall_east_1"/>
    <geom name="wall_east_2" type="box" pos="4.050 2.000 0.750" size="0.050 1.000 0.750" material="wall_east_2"/>
    <geom name="wall_west_0" type="box" pos="-4.050 -2.000 0.750" size="0.050 1.000 0.750" material="wall_west_0"/>
    <geom name="wall_west_1" type="box" pos="-4.050 0.000 0.750" size="0.050 1.000 0.750" material="wall_west_1"/>
    <geom name="wall_west_2" type="box" pos="-4.050 2.000 0.750" size="0.050 1.000 0.750" material="wall_west_2"/>
    <geom name="pillar_1" type="cylinder" pos="-2.0 1.2 0.5" size="0.25 0.5" material="wood"/>
    <geom name="pillar_2" type="cylinder" pos="1.5 -1.5 0.5" size="0.2 0.5" material="poster"/>
    <geom name="pillar_3" type="cylinder" pos="2.6 1.4 0.4" size="0.3 0.4" material="carpet"/>
    <geom name="crate_1" type="box" pos="-1.8 -1.6 0.3" size="0.35 0.3 0.3" euler="0 0 20" material="wood"/>
    <geom name="crate_2" type="box" pos="0.6 1.3 0.4" size="0.4 0.25 0.4" material="poster"/>
    <geom name="crate_3" type="box" pos="3.2 -0.8 0.25" size="0.3 0.3 0.25" euler="0 0 -30" material="carpet"/>
    <site name="spawn" pos="-0.5 -0.2 0" euler="0 0 10"/>
  </worldbody>
</mujoco>
