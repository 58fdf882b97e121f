"""
Bag writing and reading: rosbag2 MCAP bags from SampleBlocks, crash-safe, and back to arrays.

The only package that imports rosbags or mcap.
"""

from .reader import BagData, read_bag
from .writer import BagWriter, RecoveryReport, recover_bag

__all__ = ['BagData', 'BagWriter', 'read_bag', 'recover_bag', 'RecoveryReport']
