"""
Dotted field paths such as ``linear_acceleration.y`` or ``status[0].values[1].value``.

:func:`check_field` checks a path against a message definition before any message arrives;
:func:`get_field` follows it in a message.
"""

from __future__ import annotations

import re
from typing import Any

from rosidl_parser import definition as idl

from reb_ros.errors import TopicError
from reb_ros.topic_tools.message_types import fields, namespaced_class, type_name

__all__ = ['split_path', 'get_field', 'check_field']

_INDEX = re.compile(r'^([A-Za-z_]\w*)?((?:\[-?\d+\])*)$')


def split_path(path: str) -> list[str | int]:
    """
    Split a field path into field names and indices.

    Parameters
    ----------
    path : str
        Dotted field names, each optionally followed by ``[index]``.

    Returns
    -------
    list of str or int
        ``'status[0].name'`` gives ``['status', 0, 'name']``.

    Raises
    ------
    TopicError
        The path is not of that form.

    """
    steps: list[str | int] = []
    for part in path.split('.'):
        match = _INDEX.match(part)
        if not part or match is None:
            msg = f'Field path {path!r} is not of the form name.name[index].'
            raise TopicError(msg)
        if match.group(1):
            steps.append(match.group(1))
        steps += [int(i) for i in re.findall(r'-?\d+', match.group(2))]
    return steps


def get_field(msg: Any, path: str) -> Any:
    """
    Return the value at a dotted field path such as ``linear_acceleration.y`` or ``data[3]``.

    Parameters
    ----------
    msg : message
        The message.
    path : str
        Dotted field names, each optionally followed by ``[index]``.

    Returns
    -------
    object
        The field's value (a message, array or scalar).

    Raises
    ------
    TopicError
        A name or index along the path does not exist.

    """
    value = msg
    done: list[str] = []
    for step in split_path(path):
        if isinstance(step, int):
            try:
                value = value[step]
            except (IndexError, TypeError, KeyError):
                msg_ = f'Field path {path!r}: {".".join(done) or "the message"} has no [{step}].'
                raise TopicError(msg_) from None
            done[-1:] = [f'{done[-1]}[{step}]'] if done else [f'[{step}]']
            continue
        names = getattr(value, 'get_fields_and_field_types', None)
        if names is None or step not in names():
            where = '.'.join(done) or type_name(type(msg))
            known = ', '.join(names()) if names is not None else 'none'
            msg_ = f'Field path {path!r}: {where} has no field {step!r} (fields: {known}).'
            raise TopicError(msg_)
        value = getattr(value, step)
        done.append(step)
    return value


def check_field(klass: type, path: str) -> None:
    """
    Check a field path against a message definition (before any message arrives).

    Parameters
    ----------
    klass : type
        The message class.
    path : str
        Dotted field names, each optionally followed by ``[index]``.

    Raises
    ------
    TopicError
        A name along the path is not a field, or an index follows a field that is not an
        array or sequence.

    """
    t: Any = None
    known = dict(fields(klass))
    where = type_name(klass)
    for step in split_path(path):
        if isinstance(step, int):
            if not isinstance(t, idl.AbstractNestedType):
                msg = f'Field path {path!r}: {where} is not an array, it has no [{step}].'
                raise TopicError(msg)
            t = t.value_type
            where = f'{where}[{step}]'
            continue
        if isinstance(t, idl.NamespacedType):
            known = dict(fields(namespaced_class(t)))
        elif t is not None:
            msg = f'Field path {path!r}: {where} is not a message, it has no {step!r}.'
            raise TopicError(msg)
        if step not in known:
            msg = (f'Field path {path!r}: {where} has no field {step!r} '
                   f'(fields: {", ".join(known) or "none"}).')
            raise TopicError(msg)
        t = known[step]
        where = step if where == type_name(klass) else f'{where}.{step}'
