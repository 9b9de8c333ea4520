<?xml version="1.0"?>
<!-- survfuse's ROS 2 interfaces as an ament_cmake package. The .msg files live in the
     repository's top-level msg/ (the Rust structs in crates/ros/src/msg.rs mirror them);
     CMakeLists.txt hands them to rosidl from there. -->
<package format="3">
  <name>survfuse_msgs</name>
  <version>0.1.0</version>
  <description>
    Messages of survfuse, an air-traffic surveillance fusion node set: raw ASTERIX packets,
    radar plots and ADS-B reports, straight sections, radar biases and noise, ADS-B latency
    estimates, reference trajectories, corrected reports and system tracks.
  </description>
  <!-- No project address exists yet: .invalid (RFC 2606) says so and passes catkin_pkg's check. -->
  <maintainer email="maintainers@survfuse.invalid">survfuse developers</maintainer>
  <!-- The project has not chosen a licence yet; this field follows it when it does. -->
  <license>none chosen yet</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
