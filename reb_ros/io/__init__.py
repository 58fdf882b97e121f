"""
Bag writing and reading: rosbag2 MCAP bags from SampleBlocks, crash-safe, and back to arrays.

The only package that imports rosbags or mcap. :class:`BlockEncoder` turns SampleBlocks into
the CDR messages that the node publishes and the writer records (one implementation for both).
"""

from .encoder import TOPIC_TYPES, BlockEncoder
from .reader import BagData, BagSummary, FileSummary, check_bag, describe_bag, read_bag
from .writer import BagWriter, FileRecovery, RecoveryReport, recover_bag

__all__ = ['BagData', 'BagSummary', 'BagWriter', 'BlockEncoder', 'FileRecovery',
           'FileSummary', 'RecoveryReport', 'TOPIC_TYPES', 'check_bag', 'describe_bag', 'read_bag',
           'recover_bag']
