"""
Rolling element bearing simulation for ROS 2.

Bearing specs (``config/bearings/*.yaml``) are built into model arrays, advanced by numba
kernels, and published as ROS 2 messages (``reb_ros.node``), written to bags (``reb_ros.io``)
or analysed (``reb_ros.analysis``).
"""

__version__ = '0.1.0'
