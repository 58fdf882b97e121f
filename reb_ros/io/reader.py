"""
Read a bag written by :class:`~reb_ros.io.writer.BagWriter` (or any rosbag2 bag with its topics).

Messages come from rosbags' rosbag2 reader as raw CDR; each topic is parsed in one numpy pass
through its fixed layout (checked byte for byte against the first message's layout), falling
back to the typestore's deserialiser when a topic's messages do not share one layout.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
import os
from pathlib import Path
import struct
from typing import Union

import numpy as np
from rosbags.rosbag2 import Reader, ReaderError
import yaml

from ..errors import BagError
from . import messages as msgs

PathLike = Union[str, os.PathLike]


@dataclass(frozen=True, eq=False)
class BagData:
    """
    The content of a bag as arrays (SI units, times in seconds from the bag's stamps).

    Attributes
    ----------
    path : Path
        Bag directory.
    sample_rate : float
        Sample rate of ``/vibration`` (Hz): ``reb.sample_rate_hz`` or, without it, from the
        stamps; nan when there are fewer than two samples.
    vibration_ns : ndarray (n,) int64
        Header stamps of ``/vibration`` (ns).
    vibration_t : ndarray (n,)
        The same in seconds.
    vibration : ndarray (n, 3)
        Linear acceleration (m/s^2).
    angular_velocity : ndarray (n, 3)
        Angular velocity (rad/s).
    cage_t, cage_speed : ndarray (m,)
        ``/cage_speed`` stamps (s) and ``twist.angular.z`` (rad/s).
    shaft_t, shaft_speed : ndarray (m,)
        ``/shaft_speed`` stamps (s) and ``twist.angular.z`` (rad/s).
    pose_t : ndarray (m,)
        ``/ring_pose`` stamps (s).
    ring_position : ndarray (m, 3)
        Inner-ring centre relative to the outer ring (m).
    ring_tilt : ndarray (m, 4)
        Ring tilt quaternion (w, x, y, z), the SampleBlock convention.
    loads_t : ndarray (m,)
        ``/contact_loads`` log times (s): the message has no header.
    load_inner, load_outer : ndarray (m, z)
        Contact loads (N).
    metadata : dict
        ``custom_data`` of ``metadata.yaml``.
    topics : dict
        Topic -> (message type, message count), all topics of the bag.
    """

    path: Path
    sample_rate: float
    vibration_ns: np.ndarray
    vibration_t: np.ndarray
    vibration: np.ndarray
    angular_velocity: np.ndarray
    cage_t: np.ndarray
    cage_speed: np.ndarray
    shaft_t: np.ndarray
    shaft_speed: np.ndarray
    pose_t: np.ndarray
    ring_position: np.ndarray
    ring_tilt: np.ndarray
    loads_t: np.ndarray
    load_inner: np.ndarray
    load_outer: np.ndarray
    metadata: dict[str, str]
    topics: dict[str, tuple[str, int]]


def _stack(raws: list, size: int) -> np.ndarray:
    if {len(r) for r in raws} != {size}:
        raise BagError('The messages differ in size from the layout.')
    return np.frombuffer(b''.join(raws), dtype=np.uint8).reshape(len(raws), size)


def _decode_stamped(msgtype: str, raws: list) -> tuple[np.ndarray, np.ndarray]:
    if not raws:
        return np.zeros(0, dtype=np.int64), np.zeros((0, msgs.n_values(msgtype)))
    ts = msgs.typestore()
    first = ts.deserialize_cdr(raws[0], msgtype)
    layout = msgs.stamped_layout(msgtype, first.header.frame_id)
    try:
        values, ns = layout.unpack(_stack(raws, layout.size))
        return ns, values
    except BagError:
        pairs = [msgs.stamped_values(msgtype, ts.deserialize_cdr(r, msgtype)) for r in raws]
        return (np.array([p[0] for p in pairs], dtype=np.int64),
                np.stack([p[1] for p in pairs]))


def _decode_loads(raws: list) -> tuple[np.ndarray, int]:
    if not raws:
        return np.zeros((0, 0)), 0
    ts = msgs.typestore()
    first = ts.deserialize_cdr(raws[0], msgs.FLOAT64_MULTI_ARRAY)
    dims = first.layout.dim
    if len(dims) == 2 and dims[0].size == 2:
        z = int(dims[1].size)
    else:
        z = len(first.data) // 2
    try:
        layout = msgs.loads_layout(z)
        values, _ = layout.unpack(_stack(raws, layout.size))
    except BagError:
        values = np.stack([np.asarray(ts.deserialize_cdr(r, msgs.FLOAT64_MULTI_ARRAY).data,
                                      dtype=np.float64) for r in raws])
    if values.shape[1] != 2 * z:
        message = (f'The /contact_loads messages hold {values.shape[1]} values, expected 2 z '
                   f'= {2 * z}.')
        raise BagError(message)
    return values, z


def _read_custom(path: Path) -> dict[str, str]:
    meta = path / 'metadata.yaml'
    try:
        info = yaml.safe_load(meta.read_text(encoding='utf-8'))['rosbag2_bagfile_information']
    except OSError as exc:
        message = (f'Cannot read the bag {str(path)!r}: its metadata.yaml cannot be read '
                   f'({exc.strerror or exc}).')
        raise BagError(message) from None
    except (yaml.YAMLError, KeyError, TypeError):
        message = (f'Cannot read the bag {str(path)!r}: its metadata.yaml is not rosbag2 '
                   'metadata.')
        raise BagError(message) from None
    custom = info.get('custom_data') if isinstance(info, dict) else None
    return {str(k): str(v) for k, v in (custom or {}).items()}


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


def read_bag(path: PathLike) -> BagData:
    """
    Read the topics of a reb_ros bag into arrays.

    Parameters
    ----------
    path : str or path-like
        Bag directory (``metadata.yaml`` and its MCAP file).

    Returns
    -------
    BagData
        Arrays per topic, the run metadata and the topic list.

    Raises
    ------
    BagError
        When the bag is missing or cannot be read (a bag whose writer died needs
        :func:`~reb_ros.io.writer.recover_bag` first).
    """
    path = Path(path)
    if not path.exists():
        raise BagError(f'Cannot read the bag {str(path)!r}: it does not exist.')
    if not path.is_dir():
        message = (f'Cannot read the bag {str(path)!r}: it is not a directory (a rosbag2 bag '
                   'is a directory with metadata.yaml).')
        raise BagError(message)
    custom = _read_custom(path)
    raws: dict[str, list] = defaultdict(list)
    log_ns: dict[str, list] = defaultdict(list)
    try:
        with Reader(path) as reader:
            topics = {name: (info.msgtype, int(info.msgcount))
                      for name, info in reader.topics.items()}
            wanted = [c for c in reader.connections
                      if msgs.TOPICS.get(c.topic) == c.msgtype]
            if wanted:
                for conn, stamp, raw in reader.messages(connections=wanted):
                    raws[conn.topic].append(raw)
                    log_ns[conn.topic].append(stamp)
    except (ReaderError, OSError, ValueError, KeyError, IndexError, EOFError,
            struct.error) as exc:
        message = (f'Cannot read the bag {str(path)!r}: {exc} (if its writer died, '
                   'recover_bag can rebuild it).')
        raise BagError(message) from None

    vib_ns, imu = _decode_stamped(msgs.IMU, raws['/vibration'])
    cage_ns, cage = _decode_stamped(msgs.TWIST_STAMPED, raws['/cage_speed'])
    shaft_ns, shaft = _decode_stamped(msgs.TWIST_STAMPED, raws['/shaft_speed'])
    pose_ns, pose = _decode_stamped(msgs.POSE_STAMPED, raws['/ring_pose'])
    loads, z = _decode_loads(raws['/contact_loads'])
    if z == 0 and 'reb.z' in custom:
        z = int(custom['reb.z'])
        loads = np.zeros((0, 2 * z))
    # Float64MultiArray has no header: its log times are the stamps the writer gave it.
    loads_ns = np.array(log_ns['/contact_loads'], dtype=np.int64)

    rate = float('nan')
    if 'reb.sample_rate_hz' in custom:
        rate = float(custom['reb.sample_rate_hz'])
    elif len(vib_ns) > 1:
        rate = 1e9 / float(np.median(np.diff(vib_ns)))

    a0, w0 = msgs.IMU_LINEAR_ACCELERATION, msgs.IMU_ANGULAR_VELOCITY
    return BagData(
        path=path,
        sample_rate=rate,
        vibration_ns=_frozen(vib_ns),
        vibration_t=_frozen(vib_ns / 1e9),
        vibration=_frozen(imu[:, a0:a0 + 3]),
        angular_velocity=_frozen(imu[:, w0:w0 + 3]),
        cage_t=_frozen(cage_ns / 1e9),
        cage_speed=_frozen(cage[:, 5]),
        shaft_t=_frozen(shaft_ns / 1e9),
        shaft_speed=_frozen(shaft[:, 5]),
        pose_t=_frozen(pose_ns / 1e9),
        ring_position=_frozen(pose[:, :3]),
        ring_tilt=_frozen(pose[:, [6, 3, 4, 5]]),
        loads_t=_frozen(loads_ns / 1e9),
        load_inner=_frozen(loads[:, :z]),
        load_outer=_frozen(loads[:, z:]),
        metadata=custom,
        topics=topics,
    )
