<robot name="welded">
  <!-- Closed-form merge: 2 kg + 1 kg, the second welded 1 m along x, turned 90 deg about z. -->
  <link name="a">
    <inertial>
      <mass value="2"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/>
    </inertial>
  </link>
  <link name="b">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>
    </inertial>
  </link>
  <link name="c">
    <inertial>
      <mass value="0.5"/>
      <origin xyz="0 0.2 0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="c_tip"/>
  <joint name="weld" type="fixed">
    <origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/>
    <parent link="a"/>
    <child link="b"/>
  </joint>
  <joint name="hinge" type="revolute">
    <origin xyz="0 0.5 0"/>
    <axis xyz="0 0 2"/>
    <parent link="b"/>
    <child link="c"/>
    <limit lower="-1" upper="1" effort="10" velocity="5"/>
  </joint>
  <joint name="tip" type="fixed">
    <origin xyz="0 0.4 0"/>
    <parent link="c"/>
    <child link="c_tip"/>
  </joint>
</robot>
