"""
Recovery of a bag whose writer died: rebuild each truncated MCAP and ``metadata.yaml``.

:func:`recover_bag` keeps every complete chunk of every storage file: a finished file is left
as it is, a truncated one is walked record by record up to the first truncated or corrupt
record and rewritten with what it holds (the original is kept as ``*.mcap.broken``), and
``metadata.yaml`` is written again from what was found.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import io
import logging
import mmap
import os
from pathlib import Path
import re
from typing import Optional

from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk
import yaml

from ..errors import BagError
from .metadata import METADATA_NAME, STREAM_METADATA_NAME, bag_info, write_metadata_yaml
from .storage import MAGIC, PathLike, finished, open_mcap, oserror_text

_LOG = logging.getLogger(__name__)

__all__ = ['FileRecovery', 'RecoveryReport', 'readable_topics', 'recover_bag']


@dataclass(frozen=True)
class FileRecovery:
    """
    What :func:`recover_bag` found and did in one storage file.

    Attributes
    ----------
    mcap_path : Path
        The file (rewritten or intact).
    broken_path : Path or None
        Where the damaged original was moved; None when the file was intact.
    was_complete : bool
        Whether the file already had its summary and footer.
    message_counts : dict
        Topic -> messages kept.
    bytes_valid : int
        Length of the readable prefix of the original file.
    bytes_dropped : int
        Bytes after it that could not be used (a truncated or corrupt record).
    reason : str
        Why the scan stopped early ('' when the file was complete).
    kept : bool
        False for a file that held nothing at all (created just before a crash): it is moved
        aside and no longer listed in ``metadata.yaml``.
    """

    mcap_path: Path
    broken_path: Optional[Path]
    was_complete: bool
    message_counts: dict[str, int]
    bytes_valid: int
    bytes_dropped: int
    reason: str
    kept: bool = True


@dataclass(frozen=True)
class RecoveryReport:
    """
    What :func:`recover_bag` found and did: one :class:`FileRecovery` per file, and the totals.

    Attributes
    ----------
    path : Path
        Bag directory.
    files : tuple of FileRecovery
        Per storage file, in bag order (at least one of them kept).
    """

    path: Path
    files: tuple[FileRecovery, ...] = field(default=())

    @property
    def _kept(self) -> list[FileRecovery]:
        return [f for f in self.files if f.kept]

    @property
    def mcap_path(self) -> Path:
        """The last storage file kept (the only one of a single-file bag)."""
        return self._kept[-1].mcap_path

    @property
    def broken_path(self) -> Optional[Path]:
        """Where the last damaged original was moved; None when every file was intact."""
        moved = [f.broken_path for f in self.files if f.broken_path is not None]
        return moved[-1] if moved else None

    @property
    def was_complete(self) -> bool:
        """Whether every file had its summary and footer (then only metadata.yaml changed)."""
        return all(f.was_complete for f in self.files)

    @property
    def message_counts(self) -> dict[str, int]:
        """Topic -> messages kept, over all files."""
        counts: dict[str, int] = {}
        for f in self._kept:
            for topic, n in f.message_counts.items():
                counts[topic] = counts.get(topic, 0) + n
        return counts

    @property
    def message_count(self) -> int:
        """Messages kept in all topics."""
        return sum(self.message_counts.values())

    @property
    def bytes_valid(self) -> int:
        """Total length of the readable prefixes of the original files."""
        return sum(f.bytes_valid for f in self.files)

    @property
    def bytes_dropped(self) -> int:
        """Bytes after those prefixes that could not be used."""
        return sum(f.bytes_dropped for f in self.files)

    @property
    def reason(self) -> str:
        """Why scans stopped early ('' when every file was complete), per file if several."""
        if len(self.files) == 1:
            return self.files[0].reason
        return '; '.join(f'{f.mcap_path.name}: {f.reason}' for f in self.files if f.reason)

    def describe(self) -> str:
        """
        Return a human-readable account of the recovery, one line per file and a total.

        Returns
        -------
        str
        """
        lines = []
        for f in self.files:
            n = sum(f.message_counts.values())
            if not f.kept:
                state = f'empty, moved to {f.broken_path.name}'
            elif f.was_complete:
                state = 'intact'
            else:
                state = (f'rebuilt ({f.bytes_dropped} B dropped: {f.reason}); original kept as '
                         f'{f.broken_path.name}')
            lines.append(f'{f.mcap_path.name}: {n} messages, {state}')
        lines.append(f'{self.path}: {self.message_count} messages in '
                     f'{len(self._kept)} file(s), {self.bytes_dropped} B dropped; '
                     'metadata.yaml rewritten')
        return '\n'.join(lines)


@dataclass
class _Scan:
    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    messages: list[Message]
    metadata: list[Metadata]
    complete: bool
    valid_end: int
    size: int
    reason: str
    counts: dict[int, int] = field(default_factory=dict)
    first_ns: int = 0
    last_ns: int = 0


def _scan_mcap(path: Path) -> _Scan:
    """
    Walk an MCAP record by record, stopping at the first truncated or corrupt record.

    Parameters
    ----------
    path : Path
        The MCAP file.

    Returns
    -------
    _Scan
        Schemas, channels, messages (in file order) and metadata records of the readable
        prefix, whether the file was complete, and where and why the walk stopped.

    Raises
    ------
    BagError
        When the file cannot be opened or does not start with the MCAP magic.
    """
    try:
        with open(path, 'rb') as f:
            size = os.fstat(f.fileno()).st_size
            if size < len(MAGIC):
                raise BagError(f'The file {str(path)!r} is too short to be an MCAP ({size} B).')
            with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as mm:
                scan = _walk(path, mm, size)
    except OSError as exc:
        raise BagError(f'Cannot read {str(path)!r}: {oserror_text(exc)}.') from None
    for m in scan.messages:
        scan.counts[m.channel_id] = scan.counts.get(m.channel_id, 0) + 1
    times = [m.log_time for m in scan.messages if m.channel_id in scan.channels]
    scan.first_ns, scan.last_ns = min(times, default=0), max(times, default=0)
    return scan


def _walk(path: Path, mm: mmap.mmap, size: int) -> _Scan:
    if mm[:8] != MAGIC:
        raise BagError(f'The file {str(path)!r} does not start with the MCAP magic.')
    scan = _Scan({}, {}, [], [], False, 8, size, '')
    pos = 8
    while True:
        if pos + 9 > size:
            scan.reason = f'the file ends inside a record header at byte {pos}'
            break
        opcode = mm[pos]
        length = int.from_bytes(mm[pos + 1:pos + 9], 'little')
        end = pos + 9 + length
        if end > size:
            scan.reason = (f'record 0x{opcode:02x} at byte {pos} needs {length} B but the file '
                           f'ends at {size}')
            break
        stream = ReadDataStream(io.BytesIO(mm[pos + 9:end]))
        try:
            if opcode == 0x03:
                schema = Schema.read(stream)
                scan.schemas[schema.id] = schema
            elif opcode == 0x04:
                channel = Channel.read(stream)
                scan.channels[channel.id] = channel
            elif opcode == 0x05:
                scan.messages.append(Message.read(stream, length))
            elif opcode == 0x06:
                records = breakup_chunk(Chunk.read(stream), validate_crc=True)
                for record in records:
                    if isinstance(record, Schema):
                        scan.schemas[record.id] = record
                    elif isinstance(record, Channel):
                        scan.channels[record.id] = record
                    else:
                        scan.messages.append(record)
            elif opcode == 0x0C:
                scan.metadata.append(Metadata.read(stream))
            elif opcode in (0x0F, 0x02):   # data end, footer: the data section is whole
                scan.valid_end = end
                scan.complete = (mm[size - 8:size] == MAGIC)
                if not scan.complete:
                    scan.reason = 'the summary section is truncated'
                break
        except Exception as exc:  # noqa: B902 - any decoding failure ends the readable prefix
            scan.reason = f'record 0x{opcode:02x} at byte {pos} is corrupt ({exc!r})'
            break
        scan.valid_end = end
        pos = end
    return scan


def _summary_scan(path: Path) -> Optional[_Scan]:
    """
    Describe a finished MCAP from its summary section, without decompressing its chunks.

    Returns None when the file lacks the trailing magic or a usable summary (then it is
    walked instead).
    """
    size, complete = finished(path)
    if not complete:
        return None
    try:
        with open(path, 'rb') as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is None or summary.statistics is None:
                return None
            metadata = [Metadata(name=m.name, metadata=dict(m.metadata))
                        for m in reader.iter_metadata()]
    except OSError as exc:
        raise BagError(f'Cannot read {str(path)!r}: {oserror_text(exc)}.') from None
    except Exception:  # noqa: B902 - a damaged summary: walk the file instead
        return None
    stats = summary.statistics
    scan = _Scan(dict(summary.schemas), dict(summary.channels), [], metadata, True, size, size,
                 '')
    scan.counts = {int(k): int(v) for k, v in stats.channel_message_counts.items()}
    if stats.message_count:
        scan.first_ns, scan.last_ns = int(stats.message_start_time), int(stats.message_end_time)
    return scan


def _index_key(path: Path) -> tuple[str, int, str]:
    match = re.fullmatch(r'(.*)_(\d+)', path.stem)
    if match:
        return (match.group(1), int(match.group(2)), path.name)
    return (path.stem, -1, path.name)


def _bag_files(path: Path) -> list[Path]:
    """Storage files of a bag: those metadata.yaml lists, in its order, then any others."""
    listed: list[Path] = []
    meta = path / 'metadata.yaml'
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_text(encoding='utf-8'))['rosbag2_bagfile_information']
            listed = [path / Path(p).name for p in info['relative_file_paths']]
        except (OSError, yaml.YAMLError, KeyError, TypeError):
            listed = []
    files = [p for p in listed if p.is_file()]
    others = sorted((p for p in path.glob('*.mcap') if p.is_file() and p not in files),
                    key=_index_key)
    files += others
    if not files:
        raise BagError(f'Cannot recover the bag {str(path)!r}: it holds no .mcap file.')
    return files


def _free_name(path: Path) -> Path:
    candidate = path.with_name(path.name + '.broken')
    i = 1
    while candidate.exists():
        candidate = path.with_name(f'{path.name}.broken.{i}')
        i += 1
    return candidate


def _is_empty_start(path: Path) -> bool:
    """Whether a file holds nothing but (a prefix of) the MCAP magic: created, never written."""
    try:
        data = path.read_bytes()[:len(MAGIC) + 1]
    except OSError:
        return False
    return len(data) < len(MAGIC) and MAGIC.startswith(data)


def _rewrite(mcap_path: Path, scan: _Scan) -> Path:
    """Move a broken MCAP aside and write a valid one with its readable messages."""
    broken = _free_name(mcap_path)
    kept = [m for m in scan.messages if m.channel_id in scan.channels]
    try:
        os.replace(mcap_path, broken)
        with open(mcap_path, 'xb') as stream:
            writer = open_mcap(stream)
            schema_ids = {sid: writer.register_schema(s.name, s.encoding, s.data)
                          for sid, s in sorted(scan.schemas.items())}
            channel_ids = {cid: writer.register_channel(c.topic, c.message_encoding,
                                                        schema_ids.get(c.schema_id, 0),
                                                        dict(c.metadata))
                           for cid, c in sorted(scan.channels.items())}
            for record in scan.metadata:
                if record.name != 'rosbag2':
                    writer.add_metadata(record.name, dict(record.metadata))
            for m in kept:
                writer.add_message(channel_ids[m.channel_id], m.log_time, m.data,
                                   m.publish_time, m.sequence)
            writer.finish()
            stream.flush()
            os.fsync(stream.fileno())
    except OSError as exc:
        message = f'Cannot rewrite the bag file {str(mcap_path)!r}: {oserror_text(exc)}.'
        raise BagError(message) from None
    return broken


def _bag_dir(path: PathLike, action: str) -> Path:
    """Return the bag directory as a Path; a BagError ('Cannot ACTION the bag ...') if none."""
    path = Path(path)
    if not path.is_dir():
        raise BagError(f'Cannot {action} the bag {str(path)!r}: it is not a directory.')
    return path


def _topic_counts(scan: _Scan, topics: dict[str, list]) -> dict[str, int]:
    """Return topic -> messages of one scanned file; add them to ``topics`` (type, count)."""
    counts: dict[str, int] = {}
    for cid in sorted(scan.channels):
        channel = scan.channels[cid]
        schema = scan.schemas.get(channel.schema_id)
        n = scan.counts.get(cid, 0)
        counts[channel.topic] = counts.get(channel.topic, 0) + n
        entry = topics.setdefault(channel.topic, [schema.name if schema else '', 0])
        entry[1] += n
    return counts


def readable_topics(path: PathLike) -> dict[str, tuple[str, int]]:
    """
    Count the messages that :func:`recover_bag` would keep, without changing anything.

    The same files are read the same way (a finished one from its summary, a truncated one
    record by record up to the first truncated or corrupt record), so for a bag whose writer
    died these are the counts its complete chunks hold, unlike the stale ones of its
    ``metadata.yaml``.

    Parameters
    ----------
    path : str or path-like
        The bag directory.

    Returns
    -------
    dict
        Topic -> (message type, readable messages), over all storage files.

    Raises
    ------
    BagError
        When the path is not a directory, holds no MCAP file or one cannot be read.
    """
    path = _bag_dir(path, 'count the messages of')
    topics: dict[str, list] = {}
    for mcap_path in _bag_files(path):
        if not _is_empty_start(mcap_path):
            _topic_counts(_summary_scan(mcap_path) or _scan_mcap(mcap_path), topics)
    return {t: (msgtype, n) for t, (msgtype, n) in topics.items()}


def recover_bag(path: PathLike) -> RecoveryReport:
    """
    Make the bag of a process that died readable again, keeping every complete chunk.

    Every storage file (those ``metadata.yaml`` lists, then any other ``*.mcap`` of the
    directory in index order) is checked: a finished one is left as it is; one without its
    footer is walked record by record up to the first truncated or corrupt record, renamed to
    ``*.mcap.broken`` (nothing is deleted) and replaced by a valid MCAP holding the readable
    messages; one that holds nothing (created just before the crash) is only renamed.
    ``metadata.yaml`` is rewritten from what was found, ``custom_data`` from the files' ``reb``
    metadata records.

    Parameters
    ----------
    path : str or path-like
        The directory of the bag whose writer died.

    Returns
    -------
    RecoveryReport
        Counts per topic and file, and what was done.

    Raises
    ------
    BagError
        When the directory or its MCAP files are missing or unreadable.
    """
    path = _bag_dir(path, 'recover')
    results: list[FileRecovery] = []
    stats: list[tuple[str, int, int, int]] = []
    topics: dict[str, list] = {}
    custom: dict[str, str] = {}
    for mcap_path in _bag_files(path):
        if _is_empty_start(mcap_path):
            broken = _free_name(mcap_path)
            try:
                os.replace(mcap_path, broken)
            except OSError as exc:
                message = f'Cannot move {str(mcap_path)!r} aside: {oserror_text(exc)}.'
                raise BagError(message) from None
            results.append(FileRecovery(mcap_path, broken, False, {}, 0,
                                        broken.stat().st_size, 'the file is empty', kept=False))
            continue
        scan = _summary_scan(mcap_path) or _scan_mcap(mcap_path)
        broken = None if scan.complete else _rewrite(mcap_path, scan)
        counts = _topic_counts(scan, topics)
        for record in scan.metadata:
            if record.name in (METADATA_NAME, STREAM_METADATA_NAME):
                custom.update(record.metadata)
        total = sum(counts.values())
        stats.append((mcap_path.name, scan.first_ns, scan.last_ns, total))
        results.append(FileRecovery(mcap_path, broken, scan.complete, counts, scan.valid_end,
                                    scan.size - scan.valid_end, scan.reason))
    kept = [r for r in results if r.kept]
    if not kept:
        message = f'Cannot recover the bag {str(path)!r}: none of its files holds any data.'
        raise BagError(message)
    info = bag_info(stats, {t: (v[0], v[1]) for t, v in topics.items()}, custom)
    write_metadata_yaml(path, info)
    report = RecoveryReport(path, tuple(results))
    _LOG.info('Recovered %s: %d messages kept in %d file(s), %d bytes dropped (%s).', path,
              report.message_count, len(kept), report.bytes_dropped, report.reason or 'complete')
    return report
