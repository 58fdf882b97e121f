"""
Message types: the class of a type name, its fields in order, and its header stamp.

There is no rosidl_runtime_py in a PyPI-only ROS 2 installation: a class is imported from
``pkg.msg`` and described by ``get_fields_and_field_types()`` with ``SLOT_TYPES``.
"""

from __future__ import annotations

import importlib
import re
import struct
from typing import Any

from rosidl_parser import definition as idl

from reb_ros.errors import TopicError

__all__ = ['message_class', 'type_name', 'namespaced_class', 'fields', 'has_header',
           'header_stamp_ns']


def message_class(name: str) -> type:
    """
    Import the Python class of a message type.

    Parameters
    ----------
    name : str
        ``pkg/msg/Type``, ``pkg/Type`` or ``pkg.msg.Type``.

    Returns
    -------
    type
        The generated message class.

    Raises
    ------
    TopicError
        The name is malformed or the package or type is not installed.

    """
    parts = [p for p in re.split(r'[/.]', name.strip()) if p]
    if len(parts) == 2:
        parts.insert(1, 'msg')
    if len(parts) != 3 or parts[1] != 'msg':
        msg = f'Message type {name!r} is not of the form package/msg/Type.'
        raise TopicError(msg)
    package, _, cls = parts
    try:
        module = importlib.import_module(f'{package}.msg')
    except ImportError:
        msg = f'Message type {name!r}: the Python package {package!r} is not installed.'
        raise TopicError(msg) from None
    klass = getattr(module, cls, None)
    if klass is None or not hasattr(klass, 'get_fields_and_field_types'):
        msg = f'Message type {name!r}: {package}.msg has no message {cls!r}.'
        raise TopicError(msg)
    return klass


def type_name(klass: type) -> str:
    """
    Return the ``pkg/msg/Type`` name of a message class.

    Parameters
    ----------
    klass : type
        A generated message class.

    Returns
    -------
    str
        Its full type name.

    """
    package = klass.__module__.split('.')[0]
    return f'{package}/msg/{klass.__name__}'


def namespaced_class(t: idl.NamespacedType) -> type:
    """Return the class of a nested message field's rosidl type."""
    return message_class('/'.join([*t.namespaces, t.name]))


def fields(klass_or_msg: Any) -> list[tuple[str, Any]]:
    """Return (field name, rosidl type) of a message class or instance, in order."""
    names = list(klass_or_msg.get_fields_and_field_types())
    return list(zip(names, klass_or_msg.SLOT_TYPES))


def has_header(klass: type) -> bool:
    """Return whether the first field of a message class is a ``std_msgs/Header``."""
    first = fields(klass)[:1]
    if not first:
        return False
    name, t = first[0]
    return (name == 'header' and isinstance(t, idl.NamespacedType)
            and [*t.namespaces, t.name] == ['std_msgs', 'msg', 'Header'])


def header_stamp_ns(raw: bytes) -> int | None:
    """
    Read ``header.stamp`` of a serialised message whose first field is a std_msgs/Header.

    The stamp's ``int32 sec`` and ``uint32 nanosec`` are the first members after the 4-byte
    CDR encapsulation header, so a raw subscription can time messages without deserialising.

    Parameters
    ----------
    raw : bytes
        The CDR message (encapsulation header included).

    Returns
    -------
    int or None
        The stamp in ns, or None when the buffer is too short.

    """
    if len(raw) < 12:
        return None
    endian = '<' if raw[1] & 1 else '>'
    sec, nanosec = struct.unpack_from(endian + 'iI', raw, 4)
    return sec * 1_000_000_000 + nanosec
