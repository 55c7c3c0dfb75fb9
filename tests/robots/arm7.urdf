<?xml version="1.0"?>
<robot name="arm7">
  <link name="base"/>
  <link name="l1"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1575" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="100" velocity="2"/></joint>
  <link name="l2"/>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2025" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.9" upper="2.9" effort="100" velocity="2"/></joint>
  <link name="l3"/>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.2045" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="100" velocity="2"/></joint>
  <link name="l4"/>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0 0 0.2155" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-2.9" upper="2.9" effort="100" velocity="2"/></joint>
  <link name="l5"/>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="0 0 0.1845" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="100" velocity="2"/></joint>
  <link name="l6"/>
  <joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/><origin xyz="0 0 0.2155" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.9" upper="2.9" effort="100" velocity="2"/></joint>
  <link name="l7"/>
  <joint name="j7" type="revolute"><parent link="l6"/><child link="l7"/><origin xyz="0 0 0.081" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="100" velocity="2"/></joint>
  <link name="tool"/>
  <joint name="tool_joint" type="fixed"><parent link="l7"/><child link="tool"/><origin xyz="0 0 0.126" rpy="0 0 0"/></joint>
</robot>
