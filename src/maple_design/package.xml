<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>maple_design</name>
  <version>0.1.0</version>
  <description>Episodes, Iterated F-race, recording and replay, studies, command-line tools.</description>
  <maintainer email="maple-swarm@users.noreply.github.com">Maple swarm suite developers</maintainer>
  <license>Apache-2.0</license>

  <depend>maple_controller</depend>
  <depend>maple_sim</depend>
  <depend>maple_tracking</depend>
  <depend>rclpy</depend>
  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>visualization_msgs</depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <!-- test/test_linters.py runs ruff (from ros2_ws/requirements.txt): the ament linters are not
       on PyPI. -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
