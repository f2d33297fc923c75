<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>planar2dof_sim</name>
  <version>0.1.0</version>
  <description>
    Two-link planar robot arm as a virtual ROS 2 device: a multibond-graph model of rigid
    cylindrical links on flexible spring-damper joints, a cubic via-point joint trajectory,
    per-joint PID controllers over topics, and MCAP recording in rosbag2 layout.
  </description>
  <maintainer email="planar2dof-sim@example.com">The planar2dof_sim Authors</maintainer>
  <license>Apache-2.0</license>

  <!-- setup.py -->
  <build_depend>python3-setuptools</build_depend>

  <!-- ROS packages the nodes import -->
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <!-- urdf_parser_py, the URDF reader of a robot_description_file -->
  <exec_depend>urdfdom_py</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <!-- Python libraries; the -pip keys are not in rosdistro: rosdep/planar2dof_sim.yaml
       defines them (and python3-numba, whose rosdistro rule has no Ubuntu noble) -->
  <exec_depend>python3-dask-pip</exec_depend>
  <exec_depend>python3-distributed-pip</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-optuna-pip</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-pyarrow-pip</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-tqdm-pip</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>ament_xmllint</test_depend>
  <test_depend>python3-catkin-pkg-modules</test_depend>
  <!-- property-based tests: the generated bags of test/test_report_generated.py -->
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-mcap-ros2-support-pip</test_depend>
  <!-- the rigid-body reference of the URDF arms' physics tests -->
  <test_depend>python3-mujoco-pip</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-rosbags-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
