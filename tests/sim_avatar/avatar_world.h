// Inline test world built like worlds/demo/demo.xml: a 12 m corridor (x along it, 2 m wide), a 1 m
// door in its left wall at x = 5..6, and a 4 m x 3 m room behind it. No assets.
#pragma once

namespace sim_test {

inline constexpr char kCorridorAndRoom[] = R"(
<mujoco model="corridor_room">
  <option timestep="0.002"/>
  <statistic extent="10" center="6 0 1.35"/>
  <worldbody>
    <light pos="3 0 2.6" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="8 6 0.1" pos="6 1.5 0" rgba="0.5 0.5 0.5 1"/>
    <geom name="wall_right" type="box" size="6.1 0.05 1.35" pos="6 -1.05 1.35"/>
    <geom name="wall_left_a" type="box" size="2.5 0.05 1.35" pos="2.5 1.05 1.35"/>
    <geom name="wall_left_b" type="box" size="3 0.05 1.35" pos="9 1.05 1.35"/>
    <geom name="wall_end" type="box" size="0.05 1.1 1.35" pos="12.05 0 1.35"/>
    <geom name="wall_start" type="box" size="0.05 1.1 1.35" pos="-0.05 0 1.35"/>
    <geom name="room_back" type="box" size="2.1 0.05 1.35" pos="6 4.15 1.35"/>
    <geom name="room_west" type="box" size="0.05 1.5 1.35" pos="3.95 2.6 1.35"/>
    <geom name="room_east" type="box" size="0.05 1.5 1.35" pos="8.05 2.6 1.35"/>
  </worldbody>
</mujoco>)";

}  // namespace sim_test
