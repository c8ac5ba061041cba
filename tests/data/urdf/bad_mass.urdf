<robot name="bad">
  <link name="base">
    <inertial>
      <mass value="heavy"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
</robot>
