<?xml version="1.0"?>
<!-- A 3-joint arm with a two-finger gripper whose second finger mimics the
     first, and no velocity limits (velocity="0"; the trust tests' fixture). -->
<robot name="arm3-mimic">
  <link name="base"/>
  <link name="l1"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="10" velocity="0"/></joint>
  <link name="l2"/>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.9" upper="2.9" effort="10" velocity="0"/></joint>
  <link name="l3"/>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.9" upper="2.9" effort="10" velocity="0"/></joint>
  <link name="finger_left"/>
  <joint name="finger_left_joint" type="prismatic"><parent link="l3"/><child link="finger_left"/><origin xyz="0 0 0.15" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="10" velocity="0"/></joint>
  <link name="finger_right"/>
  <joint name="finger_right_joint" type="prismatic"><parent link="finger_left"/><child link="finger_right"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="10" velocity="0"/><mimic joint="finger_left_joint" multiplier="1" offset="0"/></joint>
</robot>
