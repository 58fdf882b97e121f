"""
Text of messages and field values, as ``ros2 topic echo`` prints them.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import yaml

from reb_ros.topic_tools.values import to_plain

__all__ = ['format_message', 'format_value']


class _Dumper(yaml.SafeDumper):
    """YAML block style with keys in declaration order."""


def format_message(values: Mapping[str, Any]) -> str:
    """
    Format a message dict like ``ros2 topic echo``: block YAML in field order.

    Parameters
    ----------
    values : mapping
        :func:`~reb_ros.topic_tools.values.message_to_dict` output.

    Returns
    -------
    str
        YAML text ending in a newline.

    """
    return yaml.dump(dict(values), Dumper=_Dumper, sort_keys=False, default_flow_style=False,
                     width=1 << 16, allow_unicode=True)


def format_value(value: Any) -> str:
    """
    Format one field value for ``--field``: a scalar on one line, a message as YAML.

    Parameters
    ----------
    value : object
        A field value from :func:`~reb_ros.topic_tools.fields.get_field`.

    Returns
    -------
    str
        Text without a trailing newline.

    """
    plain = to_plain(value)
    if isinstance(plain, dict):
        return format_message(plain).rstrip('\n')
    if isinstance(plain, float):
        return repr(plain)
    if isinstance(plain, str):
        return plain
    if isinstance(plain, list):
        return yaml.dump(plain, Dumper=_Dumper, default_flow_style=True, width=1 << 16).strip()
    return str(plain)
