"""
The ROS 2 side of reb_ros: the bearing node, its parameters, QoS and diagnostics.

With :mod:`reb_ros.topic_tools` (generic ROS 2 tooling, which it does not import), the only
package that imports ``rclpy`` and ROS message packages. Importing it does not import rclpy;
:mod:`reb_ros.node.bearing_node` does.
"""
