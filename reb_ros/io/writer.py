"""
Crash-safe rosbag2 MCAP writer for SampleBlocks, and recovery of a bag whose writer died.

Layout of a bag directory ``<dir>``: ``<dir>/metadata.yaml`` (rosbag2 format version 9) and
``<dir>/<dirname>_0.mcap``. The MCAP is chunked; the writer finishes a chunk and flushes it to
the operating system whenever about ``flush_interval_s`` of data (simulation or wall time) is
pending, so a SIGKILL loses at most that much. ``metadata.yaml`` is written provisionally at open
(no messages) and for real at close; :func:`recover_bag` rebuilds both files of a bag whose
process died.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
import io
import logging
import math
import mmap
import os
from pathlib import Path
import time
from typing import Optional, Union

from mcap.data_stream import ReadDataStream
from mcap.records import Channel, Chunk, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk
from mcap.writer import CompressionType, Writer
import numpy as np
import yaml

from .. import __version__
from ..errors import BagError
from ..samples import SampleBlock
from . import messages as msgs

_LOG = logging.getLogger(__name__)

MAX_KINEMATICS_RATE_HZ = 1000.0
CHUNK_SIZE = 1024 * 1024
METADATA_NAME = 'reb'
STREAM_METADATA_NAME = 'reb.stream'
LIBRARY = f'reb_ros/{__version__}'
ROS_DISTRO = 'jazzy'
_MAGIC = b'\x89MCAP0\r\n'

PathLike = Union[str, os.PathLike]


def _compression() -> CompressionType:
    try:
        import zstandard  # noqa: F401
        return CompressionType.ZSTD
    except ImportError:
        pass
    try:
        import lz4.frame  # noqa: F401
        return CompressionType.LZ4
    except ImportError:
        return CompressionType.NONE


def _open_mcap(stream: io.BufferedWriter) -> Writer:
    writer = Writer(stream, chunk_size=CHUNK_SIZE, compression=_compression())
    # rosbags refuses an MCAP whose profile is not ros2.
    writer.start(profile='ros2', library=LIBRARY)
    return writer


def _channel_metadata(msgtype: str) -> dict[str, str]:
    return {'offered_qos_profiles': '[]', 'topic_type_hash': msgs.type_hash(msgtype)}


def _safe_hash(msgtype: str) -> str:
    try:
        return msgs.type_hash(msgtype)
    except KeyError:   # a type the Jazzy typestore does not know (a foreign channel)
        return ''


def bag_info(mcap_name: str, topics: Mapping[str, tuple[str, int]], start_ns: int,
             end_ns: int, custom_data: Mapping[str, str]) -> dict:
    """
    Build the ``rosbag2_bagfile_information`` mapping (format version 9).

    Parameters
    ----------
    mcap_name : str
        File name of the single storage file, relative to the bag directory.
    topics : mapping
        Topic name -> (message type, message count), in channel order.
    start_ns, end_ns : int
        Log times of the first and last message (ns); ignored when there are no messages.
    custom_data : mapping
        String -> string metadata of the run.

    Returns
    -------
    dict
        The mapping below the top-level key of ``metadata.yaml``.
    """
    count = int(sum(c for _, c in topics.values()))
    start = int(start_ns) if count else 0
    duration = int(end_ns - start_ns) if count else 0
    return {
        'version': 9,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': count,
        'topics_with_message_count': [
            {
                'topic_metadata': {
                    'name': name,
                    'type': msgtype,
                    'serialization_format': 'cdr',
                    # rosbag2 9 reads a list of QoS profiles here; none were offered.
                    'offered_qos_profiles': [],
                    'type_description_hash': _safe_hash(msgtype),
                },
                'message_count': int(n),
            }
            for name, (msgtype, n) in topics.items()
        ],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [mcap_name],
        'files': [{
            'path': mcap_name,
            'starting_time': {'nanoseconds_since_epoch': start},
            'duration': {'nanoseconds': duration},
            'message_count': count,
        }],
        'custom_data': {str(k): str(v) for k, v in custom_data.items()},
        'ros_distro': ROS_DISTRO,
    }


class _Dumper(yaml.SafeDumper):
    """Safe dumper that writes multi-line strings (the spec YAML) as literal blocks."""


def _represent_str(dumper: yaml.SafeDumper, value: str) -> yaml.Node:
    style = '|' if '\n' in value else None
    return dumper.represent_scalar('tag:yaml.org,2002:str', value, style=style)


_Dumper.add_representer(str, _represent_str)


def _dump_info(info: dict) -> str:
    return yaml.dump(info, Dumper=_Dumper, sort_keys=False, default_flow_style=False,
                     allow_unicode=True)


def write_metadata_yaml(directory: Path, info: dict) -> None:
    """
    Write ``<directory>/metadata.yaml`` atomically (temporary file, then rename).

    Parameters
    ----------
    directory : Path
        Bag directory.
    info : dict
        Result of :func:`bag_info`.
    """
    target = directory / 'metadata.yaml'
    tmp = directory / 'metadata.yaml.tmp'
    try:
        tmp.write_text(_dump_info({'rosbag2_bagfile_information': info}), encoding='utf-8')
        os.replace(tmp, target)
    except OSError as exc:
        message = f'Cannot write the bag metadata {str(target)!r}: {exc.strerror or exc}.'
        raise BagError(message) from None


class BagWriter:
    """
    Write SampleBlocks to a rosbag2 MCAP bag directory, flushing as it goes.

    Topics: ``/vibration`` (``sensor_msgs/msg/Imu``, one per sample), ``/cage_speed`` and
    ``/shaft_speed`` (``geometry_msgs/msg/TwistStamped``, ``twist.angular.z`` in rad/s),
    ``/ring_pose`` (``geometry_msgs/msg/PoseStamped``) and ``/contact_loads``
    (``std_msgs/msg/Float64MultiArray``, dims ``race`` 2 x ``ball`` z), the last four decimated
    to ``kinematics_rate_hz`` with a phase that is continuous across blocks.

    Parameters
    ----------
    path : str or path-like
        Bag directory; created, must not exist or be empty.
    metadata : mapping
        Run metadata (e.g. ``reb.spec``, ``reb.command_line``); stored as strings in
        ``custom_data`` of ``metadata.yaml`` and in an MCAP metadata record named ``reb``.
    frame_id : str
        ``header.frame_id`` of the stamped messages.
    kinematics_rate_hz : float
        Target rate of the decimated topics (Hz), at most 1 kHz.
    z : int
        Number of rolling elements (columns of the load arrays).
    flush_interval_s : float
        Finish and flush the chunk in progress after a block once this much simulation time
        or wall time has passed since the last flush (s); 0 flushes after every block.

    Raises
    ------
    BagError
        When an argument is invalid or the directory cannot be created or written.
    """

    def __init__(self, path: PathLike, *, metadata: Mapping[str, object],
                 frame_id: str = 'bearing', kinematics_rate_hz: float = 512.0, z: int,
                 flush_interval_s: float = 1.0) -> None:
        self.path = Path(path)
        if not (isinstance(z, (int, np.integer)) and z >= 1):
            raise BagError(f'The number of rolling elements z={z!r} must be an integer >= 1.')
        if not (math.isfinite(kinematics_rate_hz)
                and 0 < kinematics_rate_hz <= MAX_KINEMATICS_RATE_HZ):
            message = (f'kinematics_rate_hz={kinematics_rate_hz!r} must be positive and at most '
                       f'{MAX_KINEMATICS_RATE_HZ:g} Hz.')
            raise BagError(message)
        if not (math.isfinite(flush_interval_s) and flush_interval_s >= 0):
            raise BagError(f'flush_interval_s={flush_interval_s!r} must be >= 0.')
        if not isinstance(frame_id, str):
            raise BagError(f'frame_id={frame_id!r} must be a string.')
        self.z = int(z)
        self.frame_id = frame_id
        self.kinematics_rate_hz = float(kinematics_rate_hz)
        self.flush_interval_s = float(flush_interval_s)
        self.custom_data: dict[str, str] = {str(k): str(v) for k, v in metadata.items()}
        self.custom_data.setdefault('reb.version', __version__)
        self.custom_data['reb.frame_id'] = frame_id
        self.custom_data['reb.kinematics_rate_hz'] = repr(self.kinematics_rate_hz)
        self.custom_data['reb.z'] = str(self.z)
        self.mcap_path = self.path / f'{self.path.name}_0.mcap'

        self._layouts = {
            '/vibration': msgs.stamped_layout(msgs.IMU, frame_id),
            '/cage_speed': msgs.stamped_layout(msgs.TWIST_STAMPED, frame_id),
            '/shaft_speed': msgs.stamped_layout(msgs.TWIST_STAMPED, frame_id),
            '/ring_pose': msgs.stamped_layout(msgs.POSE_STAMPED, frame_id),
            '/contact_loads': msgs.loads_layout(self.z),
        }
        self.counts = {topic: 0 for topic in msgs.TOPICS}
        self.sample_rate: Optional[float] = None
        self.decimation: Optional[int] = None
        self._t0: float = 0.0
        self._t0_ns = 0
        self._next_k = 0
        self._first_ns: Optional[int] = None
        self._last_ns = 0
        self._pending_s = 0.0
        self._last_flush = time.monotonic()
        self._closed = False
        self._stream: Optional[io.BufferedWriter] = None
        self._open()

    # -- opening and closing -------------------------------------------------------------

    def _open(self) -> None:
        path = self.path
        try:
            if path.exists() and not path.is_dir():
                message = f'Cannot write a bag to {str(path)!r}: it exists and is not a directory.'
                raise BagError(message)
            if path.is_dir() and any(path.iterdir()):
                message = (f'Cannot write a bag to {str(path)!r}: the directory exists and is '
                           'not empty (refusing to overwrite).')
                raise BagError(message)
            path.mkdir(parents=True, exist_ok=True)
            self._stream = open(self.mcap_path, 'xb')
        except OSError as exc:
            message = f'Cannot create the bag {str(path)!r}: {exc.strerror or exc}.'
            raise BagError(message) from None
        try:
            self._writer = _open_mcap(self._stream)
            self._channels: dict[str, int] = {}
            schemas: dict[str, int] = {}
            for topic, msgtype in msgs.TOPICS.items():
                if msgtype not in schemas:
                    schemas[msgtype] = self._writer.register_schema(
                        msgtype, 'ros2msg', msgs.msgdef(msgtype).encode())
                self._channels[topic] = self._writer.register_channel(
                    topic, 'cdr', schemas[msgtype], _channel_metadata(msgtype))
            self._writer.add_metadata(METADATA_NAME, dict(self.custom_data))
            self._stream.flush()
            self._write_yaml()
        except OSError as exc:
            message = f'Cannot write the bag {str(path)!r}: {exc.strerror or exc}.'
            raise BagError(message) from None

    def _topics(self) -> dict[str, tuple[str, int]]:
        return {t: (msgs.TOPICS[t], self.counts[t]) for t in msgs.TOPICS}

    def _write_yaml(self) -> None:
        info = bag_info(self.mcap_path.name, self._topics(), self._first_ns or 0, self._last_ns,
                        self.custom_data)
        write_metadata_yaml(self.path, info)

    def __enter__(self) -> BagWriter:
        """Return the writer itself."""
        return self

    def __exit__(self, *exc_info: object) -> None:
        """Close the bag, also when the block raised: what was written stays readable."""
        self.close()

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._closed

    def close(self) -> None:
        """
        Finish the MCAP (last chunk, summary, footer) and write the final ``metadata.yaml``.

        Calling it again does nothing.

        Raises
        ------
        BagError
            When the files cannot be written.
        """
        if self._closed:
            return
        self._closed = True
        try:
            info = bag_info(self.mcap_path.name, self._topics(), self._first_ns or 0,
                            self._last_ns, self.custom_data)
            # rosbag2 keeps a copy of metadata.yaml inside the MCAP; so do we.
            self._writer.add_metadata('rosbag2', {'serialized_metadata': _dump_info(info)})
            self._writer.finish()
            self._stream.flush()
            os.fsync(self._stream.fileno())
            self._stream.close()
        except OSError as exc:
            message = f'Cannot finish the bag {str(self.mcap_path)!r}: {exc.strerror or exc}.'
            raise BagError(message) from None
        write_metadata_yaml(self.path, info)

    def flush(self) -> None:
        """
        Finish the chunk in progress and hand everything written so far to the operating system.

        Raises
        ------
        BagError
            When the bag is closed or the file cannot be written.
        """
        if self._closed:
            raise BagError(f'The bag {str(self.path)!r} is closed; it cannot be flushed.')
        try:
            self._writer.flush()
        except OSError as exc:
            message = f'Cannot write the bag {str(self.mcap_path)!r}: {exc.strerror or exc}.'
            raise BagError(message) from None
        self._pending_s = 0.0
        self._last_flush = time.monotonic()

    # -- writing -------------------------------------------------------------------------

    def _check_block(self, block: SampleBlock) -> None:
        n = block.n
        shapes = {
            'acceleration': (n, 3), 'angular_velocity': (n, 3), 'shaft_speed': (n,),
            'cage_speed': (n,), 'ring_position': (n, 3), 'ring_tilt': (n, 4),
            'load_inner': (n, self.z), 'load_outer': (n, self.z),
        }
        for name, shape in shapes.items():
            actual = np.shape(getattr(block, name))
            if actual != shape:
                message = (f'SampleBlock.{name} has shape {actual}, expected {shape} '
                           f'(n={n}, z={self.z}).')
                raise BagError(message)
        rate = float(block.sample_rate)
        if not (math.isfinite(rate) and rate > 0):
            raise BagError(f'SampleBlock.sample_rate={block.sample_rate!r} must be positive.')
        if not (math.isfinite(block.t0) and block.t0 >= 0):
            message = f'SampleBlock.t0={block.t0!r} must be >= 0 (MCAP log times are unsigned).'
            raise BagError(message)

    def _start(self, block: SampleBlock) -> None:
        rate = float(block.sample_rate)
        decimation = max(1, round(rate / self.kinematics_rate_hz))
        if rate / decimation > MAX_KINEMATICS_RATE_HZ * (1 + 1e-12):
            message = (f'The kinematics topics would run at {rate / decimation:g} Hz '
                       f'(sample_rate={rate:g} Hz, kinematics_rate_hz='
                       f'{self.kinematics_rate_hz:g}, decimation {decimation}): at most '
                       f'{MAX_KINEMATICS_RATE_HZ:g} Hz is allowed.')
            raise BagError(message)
        self.sample_rate = rate
        self.decimation = decimation
        self._t0 = float(block.t0)
        self._t0_ns = round(block.t0 * 1e9)
        stream = {
            'reb.sample_rate_hz': repr(rate),
            'reb.decimation': str(decimation),
            'reb.kinematics_actual_rate_hz': repr(rate / decimation),
            'reb.t0_ns': str(self._t0_ns),
        }
        self.custom_data.setdefault('reb.fidelity', block.fidelity)
        for key, value in stream.items():
            self.custom_data[key] = value
        self._writer.add_metadata(STREAM_METADATA_NAME,
                                  {**stream, 'reb.fidelity': self.custom_data['reb.fidelity']})

    def _first_index(self, block: SampleBlock) -> int:
        if block.sample_rate != self.sample_rate:
            message = (f"SampleBlock.sample_rate={block.sample_rate!r} differs from the bag's "
                       f'sample rate {self.sample_rate!r}; a bag holds one rate.')
            raise BagError(message)
        exact = (block.t0 - self._t0) * self.sample_rate
        k0 = round(exact)
        if abs(exact - k0) > 1e-3:
            message = (f'SampleBlock.t0={block.t0!r} is not on the sample grid of the bag '
                       f'(t0 {self._t0!r} s + k / {self.sample_rate:g} Hz).')
            raise BagError(message)
        if k0 < self._next_k:
            message = (f'SampleBlock.t0={block.t0!r} overlaps the data already written (next '
                       f'sample expected at {self._t0 + self._next_k / self.sample_rate!r} s).')
            raise BagError(message)
        return k0

    def write_block(self, block: SampleBlock) -> None:
        """
        Append one block: n Imu messages and the decimated kinematics and loads.

        Parameters
        ----------
        block : SampleBlock
            Consecutive samples; its ``t0`` must lie on the sample grid of the first block and
            not before the end of the previous one.

        Raises
        ------
        BagError
            When the bag is closed, the block does not fit the bag, or the file cannot be
            written.
        """
        if self._closed:
            raise BagError(f'The bag {str(self.path)!r} is closed; no more blocks can be written.')
        self._check_block(block)
        if self.sample_rate is None:
            self._start(block)
        k0 = self._first_index(block)
        n = block.n
        if n == 0:
            return
        decim = self.decimation
        k = k0 + np.arange(n, dtype=np.int64)
        ns = msgs.stamps_ns(k, self.sample_rate, self._t0_ns)

        imu = np.zeros((n, msgs.IMU_VALUES))
        imu[:, msgs.IMU_ORIENTATION + 3] = 1.0           # identity, x y z w
        imu[:, msgs.IMU_ORIENTATION_COV] = -1.0          # REP 145: no orientation estimate
        imu[:, msgs.IMU_ANGULAR_VELOCITY:msgs.IMU_ANGULAR_VELOCITY + 3] = block.angular_velocity
        imu[:, msgs.IMU_LINEAR_ACCELERATION:msgs.IMU_LINEAR_ACCELERATION + 3] = \
            block.acceleration

        sel = np.arange((-k0) % decim, n, decim)
        m = sel.size
        cage = np.zeros((m, msgs.TWIST_VALUES))
        cage[:, 5] = np.asarray(block.cage_speed)[sel]
        shaft = np.zeros((m, msgs.TWIST_VALUES))
        shaft[:, 5] = np.asarray(block.shaft_speed)[sel]
        tilt = np.asarray(block.ring_tilt)[sel]
        pose = np.concatenate([np.asarray(block.ring_position)[sel], tilt[:, 1:4], tilt[:, :1]],
                              axis=1)
        loads = np.concatenate([np.asarray(block.load_inner)[sel],
                                np.asarray(block.load_outer)[sel]], axis=1)
        ns_sel = ns[sel]

        parts = [
            ('/vibration', self._layouts['/vibration'].pack(imu, ns), ns),
            ('/cage_speed', self._layouts['/cage_speed'].pack(cage, ns_sel), ns_sel),
            ('/shaft_speed', self._layouts['/shaft_speed'].pack(shaft, ns_sel), ns_sel),
            ('/ring_pose', self._layouts['/ring_pose'].pack(pose, ns_sel), ns_sel),
            ('/contact_loads', self._layouts['/contact_loads'].pack(loads), ns_sel),
        ]
        payloads: list[bytes] = []
        channels: list[np.ndarray] = []
        for topic, buf, stamps in parts:
            flat = buf.tobytes()
            size = buf.shape[1]
            payloads.extend(flat[i:i + size] for i in range(0, len(flat), size))
            channels.append(np.full(stamps.size, self._channels[topic], dtype=np.int64))
            self.counts[topic] += stamps.size
        all_ns = np.concatenate([p[2] for p in parts])
        # Time order, each sample's Imu first: streaming readers see a monotonic log.
        order = np.argsort(all_ns, kind='stable').tolist()
        chan = np.concatenate(channels).tolist()
        times = all_ns.tolist()
        add = self._writer.add_message
        try:
            for i in order:
                add(chan[i], times[i], payloads[i], times[i])
        except OSError as exc:
            message = f'Cannot write the bag {str(self.mcap_path)!r}: {exc.strerror or exc}.'
            raise BagError(message) from None

        if self._first_ns is None:
            self._first_ns = int(ns[0])
        self._last_ns = max(self._last_ns, int(ns[-1]))
        self._next_k = k0 + n
        self._pending_s += n / self.sample_rate
        if (self._pending_s >= self.flush_interval_s
                or time.monotonic() - self._last_flush >= self.flush_interval_s):
            self.flush()


# -- recovery ------------------------------------------------------------------------------


@dataclass(frozen=True)
class RecoveryReport:
    """
    What :func:`recover_bag` found and did.

    Attributes
    ----------
    path : Path
        Bag directory.
    mcap_path : Path
        The (rewritten or intact) MCAP file.
    broken_path : Path or None
        Where the damaged original was moved; None when the file was intact.
    was_complete : bool
        Whether the MCAP already had its summary and footer (then only metadata.yaml is
        rewritten).
    message_counts : dict
        Topic -> messages kept.
    bytes_valid : int
        Length of the readable prefix of the original file.
    bytes_dropped : int
        Bytes after it that could not be used (a truncated or corrupt record).
    reason : str
        Why the scan stopped early ('' when the file was complete).
    """

    path: Path
    mcap_path: Path
    broken_path: Optional[Path]
    was_complete: bool
    message_counts: dict[str, int]
    bytes_valid: int
    bytes_dropped: int
    reason: str

    @property
    def message_count(self) -> int:
        """Messages kept in all topics."""
        return sum(self.message_counts.values())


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
            if size < len(_MAGIC):
                raise BagError(f'The file {str(path)!r} is too short to be an MCAP ({size} B).')
            with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as mm:
                return _walk(path, mm, size)
    except OSError as exc:
        raise BagError(f'Cannot read {str(path)!r}: {exc.strerror or exc}.') from None


def _walk(path: Path, mm: mmap.mmap, size: int) -> _Scan:
    if mm[:8] != _MAGIC:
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
                scan.complete = (mm[size - 8:size] == _MAGIC)
                if not scan.complete:
                    scan.reason = 'the summary section is truncated'
                break
        except Exception as exc:  # noqa: B902 - any decoding failure ends the readable prefix
            scan.reason = f'record 0x{opcode:02x} at byte {pos} is corrupt ({exc!r})'
            break
        scan.valid_end = end
        pos = end
    return scan


def _find_mcap(path: Path) -> Path:
    meta = path / 'metadata.yaml'
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_text(encoding='utf-8'))['rosbag2_bagfile_information']
            files = [path / Path(p).name for p in info['relative_file_paths']]
        except (OSError, yaml.YAMLError, KeyError, TypeError):
            files = []
        if len(files) == 1 and files[0].is_file():
            return files[0]
    found = sorted(p for p in path.glob('*.mcap') if p.is_file())
    if len(found) != 1:
        message = (f'Cannot recover the bag {str(path)!r}: expected one .mcap file in it, '
                   f'found {len(found)}.')
        raise BagError(message)
    return found[0]


def _custom_data(scan: _Scan) -> dict[str, str]:
    custom: dict[str, str] = {}
    for record in scan.metadata:
        if record.name in (METADATA_NAME, STREAM_METADATA_NAME):
            custom.update(record.metadata)
    return custom


def _free_name(path: Path) -> Path:
    candidate = path.with_name(path.name + '.broken')
    i = 1
    while candidate.exists():
        candidate = path.with_name(f'{path.name}.broken.{i}')
        i += 1
    return candidate


def recover_bag(path: PathLike) -> RecoveryReport:
    """
    Make the bag of a process that died readable again, keeping every complete chunk.

    The MCAP is walked record by record up to the first truncated or corrupt record; when it
    lacks its footer the original is renamed to ``*.mcap.broken`` (nothing is deleted) and a
    valid MCAP holding the readable messages is written in its place. ``metadata.yaml`` is
    rewritten from what was found, ``custom_data`` from the MCAP's ``reb`` metadata records.

    Parameters
    ----------
    path : str or path-like
        Bag directory.

    Returns
    -------
    RecoveryReport
        Counts per topic and what was done.

    Raises
    ------
    BagError
        When the directory or its MCAP is missing or unreadable.
    """
    path = Path(path)
    if not path.is_dir():
        raise BagError(f'Cannot recover the bag {str(path)!r}: it is not a directory.')
    mcap_path = _find_mcap(path)
    scan = _scan_mcap(mcap_path)
    names = {cid: ch.topic for cid, ch in scan.channels.items()}
    types = {cid: scan.schemas[ch.schema_id].name if ch.schema_id in scan.schemas else ''
             for cid, ch in scan.channels.items()}
    counts = {names[cid]: 0 for cid in sorted(scan.channels)}
    kept = [m for m in scan.messages if m.channel_id in scan.channels]
    for message in kept:
        counts[names[message.channel_id]] += 1
    custom = _custom_data(scan)
    broken: Optional[Path] = None
    if not scan.complete:
        broken = _free_name(mcap_path)
        try:
            os.replace(mcap_path, broken)
            with open(mcap_path, 'xb') as stream:
                writer = _open_mcap(stream)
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
            message = f'Cannot rewrite the bag {str(mcap_path)!r}: {exc.strerror or exc}.'
            raise BagError(message) from None
    log_times = [m.log_time for m in kept]
    info = bag_info(mcap_path.name,
                    {names[c]: (types[c], counts[names[c]]) for c in sorted(scan.channels)},
                    min(log_times, default=0), max(log_times, default=0), custom)
    write_metadata_yaml(path, info)
    report = RecoveryReport(path, mcap_path, broken, scan.complete, counts, scan.valid_end,
                            scan.size - scan.valid_end, scan.reason)
    _LOG.info('Recovered %s: %d messages kept, %d bytes dropped (%s).', path,
              report.message_count, report.bytes_dropped, report.reason or 'complete')
    return report
