"""
The ROS 2 side of reb_ros: the bearing node, its parameters, QoS, diagnostics and topic tools.

The only package that imports ``rclpy`` and ROS message packages. Importing it does not
import rclpy; :mod:`reb_ros.node.bearing_node` does.
"""
