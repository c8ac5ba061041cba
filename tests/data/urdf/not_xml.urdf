<robot name="bad">
  <link name="base">
    <inertial>
      <mass value="1"/>
  </link>
</robot>
