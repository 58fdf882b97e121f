"""
Messages to and from nested plain values, the way ``ros2 topic pub`` and ``echo`` see them.

Values come from YAML (``{data: 1.5}``) read with ``yaml.safe_load``, as ``ros2 topic pub``
reads them: a field's rosidl type decides the conversion, so ``1e3`` for a float field is
1000.0 and for a string field the text ``'1e3'``.
"""

from __future__ import annotations

import array
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from rosidl_parser import definition as idl
import yaml

from reb_ros.errors import TopicError
from reb_ros.topic_tools.message_types import fields, namespaced_class, type_name

__all__ = ['message_to_dict', 'to_plain', 'parse_values', 'set_message_fields']

_TRUE = {'true', 'yes', 'on', '1'}
_FALSE = {'false', 'no', 'off', '0'}


def message_to_dict(msg: Any) -> dict[str, Any]:
    """
    Convert a message to nested plain Python values.

    Parameters
    ----------
    msg : message
        Any generated ROS 2 message.

    Returns
    -------
    dict
        Field -> value, in declaration order; nested messages become dicts, arrays and
        sequences lists, octets ints.

    """
    return {name: to_plain(getattr(msg, name)) for name in msg.get_fields_and_field_types()}


def to_plain(value: Any) -> Any:
    """Convert one field value as :func:`message_to_dict` does."""
    if hasattr(value, 'get_fields_and_field_types'):
        return message_to_dict(value)
    if isinstance(value, (np.ndarray, array.array)):
        return value.tolist()
    if isinstance(value, bytes):
        return value[0] if len(value) == 1 else list(value)
    if isinstance(value, (list, tuple)):
        return [to_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def parse_values(text: str | None) -> dict[str, Any]:
    """
    Parse a ``ros2 topic pub`` style value: YAML flow or block mapping, e.g. ``{data: 1.5}``.

    Parameters
    ----------
    text : str or None
        The YAML text; empty or None means ``{}`` (all fields at their defaults).

    Returns
    -------
    dict
        The mapping.

    Raises
    ------
    TopicError
        The text is not YAML or not a mapping.

    """
    if text is None or not text.strip():
        return {}
    try:
        values = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        detail = ' '.join(str(exc).split())
        msg = f'Value {text!r} is not valid YAML: {detail}.'
        raise TopicError(msg) from None
    if values is None:
        return {}
    if not isinstance(values, Mapping):
        msg = (f'Value {text!r} is a {type(values).__name__}, not a mapping of field names '
               "to values such as '{data: 1.5}'.")
        raise TopicError(msg)
    return dict(values)


def set_message_fields(msg: Any, values: Mapping[str, Any]) -> list[str]:
    """
    Set the fields of a message from nested plain values, like ``ros2 topic pub``.

    Parameters
    ----------
    msg : message
        The message to fill in (fields not named keep their current values).
    values : mapping
        Field -> value; nested messages as mappings, arrays as lists. A
        ``builtin_interfaces/Time`` given as ``now`` or a ``std_msgs/Header`` given as
        ``auto`` is stamped at each publication (the returned paths).

    Returns
    -------
    list of str
        Dotted paths of the Time fields to stamp with the current time before publishing.

    Raises
    ------
    TopicError
        A field does not exist or a value does not fit its type.

    """
    now: list[str] = []
    _set_fields(msg, values, '', now)
    return now


def _set_fields(msg: Any, values: Mapping[str, Any], prefix: str, now: list[str]) -> None:
    known = dict(fields(msg))
    for key, value in values.items():
        path = f'{prefix}.{key}' if prefix else str(key)
        if key not in known:
            msg_ = (f'Field {path!r} does not exist in {type_name(type(msg))}; its fields are '
                    f'{", ".join(known) or "(none)"}.')
            raise TopicError(msg_)
        converted = _convert(known[key], value, path, now)
        try:
            setattr(msg, key, converted)
        except (AssertionError, TypeError, ValueError) as exc:
            detail = ' '.join(str(exc).split()) or type(exc).__name__
            msg_ = f'Field {path!r} = {value!r} is rejected by the message class: {detail}.'
            raise TopicError(msg_) from None


def _convert(t: Any, value: Any, path: str, now: list[str]) -> Any:
    """Convert ``value`` for a field of any rosidl type ``t``; record ``now`` stamps."""
    if isinstance(t, idl.NamespacedType):
        klass = namespaced_class(t)
        key = type_name(klass)
        if isinstance(value, str) and value in ('now', 'auto'):
            if key == 'builtin_interfaces/msg/Time' and value == 'now':
                now.append(path)
                return klass()
            if key == 'std_msgs/msg/Header' and value == 'auto':
                now.append(f'{path}.stamp')
                return klass()
        if not isinstance(value, Mapping):
            msg = (f'Field {path!r} is a {key} message and needs a mapping of its fields, '
                   f'not {value!r}.')
            raise TopicError(msg)
        nested = klass()
        _set_fields(nested, value, path, now)
        return nested
    if isinstance(t, idl.AbstractNestedType):
        if not isinstance(value, (list, tuple)):
            msg = f'Field {path!r} is an array or sequence and needs a list, not {value!r}.'
            raise TopicError(msg)
        if isinstance(t, idl.Array) and len(value) != t.size:
            msg = f'Field {path!r} needs exactly {t.size} elements, not {len(value)}.'
            raise TopicError(msg)
        if isinstance(t, idl.BoundedSequence) and len(value) > t.maximum_size:
            msg = f'Field {path!r} holds at most {t.maximum_size} elements, not {len(value)}.'
            raise TopicError(msg)
        return [_convert(t.value_type, v, f'{path}[{i}]', now) for i, v in enumerate(value)]
    return _scalar(t, value, path)


def _scalar(t: Any, value: Any, path: str) -> Any:
    """Convert ``value`` for a field of basic or string type ``t``."""
    def bad(reason: str) -> TopicError:
        return TopicError(f'Field {path!r} = {value!r}: {reason}.')

    if isinstance(t, idl.AbstractGenericString):
        if isinstance(value, (dict, list)):
            raise bad('expected a string')
        return '' if value is None else str(value)
    if not isinstance(t, idl.BasicType):
        raise bad(f'unsupported field type {type(t).__name__}')
    name = t.typename
    if name in idl.FLOATING_POINT_TYPES:
        if isinstance(value, bool):
            raise bad('expected a number, not a boolean')
        try:
            return float(value)
        except (TypeError, ValueError):
            raise bad('expected a number') from None
    if name == 'boolean':
        if isinstance(value, bool):
            return value
        if isinstance(value, int) and value in (0, 1):
            return bool(value)
        if isinstance(value, str) and value.lower() in _TRUE | _FALSE:
            return value.lower() in _TRUE
        raise bad('expected true or false')
    if name == 'octet':
        if isinstance(value, bytes) and len(value) == 1:
            return value
        number = _integer(value, bad)
        if not 0 <= number <= 255:
            raise bad('an octet is 0..255')
        return bytes([number])
    if name in ('char', 'wchar'):
        if isinstance(value, str) and len(value) == 1:
            return value
        raise bad('expected one character')
    if name in idl.INTEGER_TYPES:
        return _integer(value, bad)
    raise bad(f'unsupported basic type {name}')


def _integer(value: Any, bad: Callable[[str], TopicError]) -> int:
    if isinstance(value, bool):
        raise bad('expected an integer, not a boolean')
    if isinstance(value, int):
        return value
    if isinstance(value, float) and value.is_integer():
        return int(value)
    if isinstance(value, str):
        try:
            return int(value, 0)
        except ValueError:
            pass
    raise bad('expected an integer')
