"""
Bag writing and reading: rosbag2 MCAP bags from SampleBlocks, crash-safe, and back to arrays.

The only package that imports rosbags or mcap. :class:`BlockEncoder` turns SampleBlocks into
the CDR messages that the node publishes and the writer records (one implementation for both).
Modules: ``encoder`` (SampleBlock -> CDR), ``messages`` (typestore and fixed-layout codecs),
``metadata`` (:class:`RunMetadata`, ``metadata.yaml``), ``storage`` (MCAP files), ``writer``
(:class:`BagWriter`), ``recovery`` (:func:`recover_bag`), ``reader`` (:func:`read_bag`, ...).
"""

from .encoder import TOPIC_TYPES, BlockEncoder
from .metadata import RunMetadata, read_run_metadata
from .reader import BagData, BagSummary, FileSummary, check_bag, describe_bag, read_bag
from .recovery import FileRecovery, RecoveryReport, readable_topics, recover_bag
from .writer import BagWriter

__all__ = ['BagData', 'BagSummary', 'BagWriter', 'BlockEncoder', 'FileRecovery',
           'FileSummary', 'RecoveryReport', 'RunMetadata', 'TOPIC_TYPES', 'check_bag',
           'describe_bag', 'read_bag', 'read_run_metadata', 'readable_topics',
           'recover_bag']
