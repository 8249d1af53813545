<!-- Wayfinder demo world: a 12 m corridor with a door into room 601, a box obstacle and a door sign.
     Units: metres. x runs along the corridor, y across it (left = +y), z up. The extent is pinned so
     that the renderer's near/far planes (0.1 m / 50 m) do not depend on the scene. -->
<mujoco model="wayfinder_demo">
  <statistic extent="10" center="6 0 1.35"/>
  <visual>
    <map znear="0.01" zfar="5"/>
    <quality shadowsize="1024" offsamples="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.35 0.35 0.35" specular="0 0 0"/>
  </visual>
  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.55 0.52 0.48" rgb2="0.42 0.40 0.37"
             width="256" height="256" mark="random" random="0.05" markrgb="0.2 0.2 0.2"/>
    <texture name="wall_tex" type="cube" builtin="flat" rgb1="0.82 0.80 0.74" width="256" height="256"
             mark="random" random="0.08" markrgb="0.45 0.43 0.40"/>
    <texture name="sign_601_tex" type="2d" file="sign_601.png"/>
    <mesh name="sign_plate" file="sign_plate.obj"/>
    <material name="floor" texture="floor_tex" texrepeat="6 6" texuniform="true"/>
    <material name="wall" texture="wall_tex"/>
    <material name="ceiling" rgba="0.9 0.9 0.9 1"/>
    <material name="sign_601" texture="sign_601_tex"/>
    <material name="obstacle" rgba="0.85 0.1 0.1 1"/>
  </asset>
  <worldbody>
    <light name="lamp_a" pos="3 0 2.6" dir="0 0 -1" diffuse="0.5 0.5 0.5" castshadow="true"/>
    <light name="lamp_b" pos="9 0 2.6" dir="0 0 -1" diffuse="0.5 0.5 0.5" castshadow="false"/>
    <!-- the third plane size is the rendering grid spacing: 1 m keeps the vertex count low -->
    <geom name="floor" type="plane" size="8 6 1" pos="6 1.5 0" material="floor"/>
    <geom name="ceiling" type="box" size="6.2 2.6 0.05" pos="6 1.5 2.75" material="ceiling"/>
    <!-- corridor walls (0.1 m thick, 2.7 m high); the left wall has a 1 m door gap at x = 5..6 -->
    <geom name="wall_right" type="box" size="6.1 0.05 1.35" pos="6 -1.05 1.35" material="wall"/>
    <geom name="wall_left_a" type="box" size="2.5 0.05 1.35" pos="2.5 1.05 1.35" material="wall"/>
    <geom name="wall_left_b" type="box" size="3 0.05 1.35" pos="9 1.05 1.35" material="wall"/>
    <geom name="wall_end" type="box" size="0.05 1.1 1.35" pos="12.05 0 1.35" material="wall"/>
    <geom name="wall_start" type="box" size="0.05 1.1 1.35" pos="-0.05 0 1.35" material="wall"/>
    <!-- room 601 behind the door: 4 m x 3 m -->
    <geom name="room_back" type="box" size="2.1 0.05 1.35" pos="6 4.15 1.35" material="wall"/>
    <geom name="room_west" type="box" size="0.05 1.5 1.35" pos="3.95 2.6 1.35" material="wall"/>
    <geom name="room_east" type="box" size="0.05 1.5 1.35" pos="8.05 2.6 1.35" material="wall"/>
    <!-- the sign plate of room 601, beside the door at 1.5 m, facing the corridor -->
    <geom name="sign_601" type="mesh" mesh="sign_plate" pos="6.45 0.996 1.5" material="sign_601"
          contype="0" conaffinity="0"/>
    <!-- a box obstacle in the corridor -->
    <geom name="obstacle_box" type="box" size="0.25 0.25 0.4" pos="3.5 -0.3 0.4" material="obstacle"/>
    <!-- cameras: MuJoCo cameras look along their -z; xyaxes gives their x (right) and y (up) axes -->
    <camera name="corridor" pos="0.5 0 1.0" xyaxes="0 -1 0 0.1736 0 0.9848" fovy="45"/>
    <camera name="sign" pos="6.45 -0.95 1.5" xyaxes="1 0 0 0 0 1" fovy="45"/>
  </worldbody>
</mujoco>
