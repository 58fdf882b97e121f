"""
Load and dump bearing specifications: YAML in, a validated :class:`BearingSpec` out, and back.

A spec is a YAML mapping whose keys are the field names of :class:`BearingSpec` and its nested
dataclasses (SI units). Loading is reading (:mod:`reb_ros.spec.read`: bundled names, files, the
YAML dialect in which ``207e9`` is a number) followed by validation
(:mod:`reb_ros.spec.validate`); every failure is a :class:`SpecError` with a one-line message
naming the origin, the dotted key (``inner_ring.groove_radius``), the value and the reason.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
import typing

import yaml

from reb_ros.spec.read import bundled_names, read_spec_source, yaml_load
from reb_ros.spec.schema import BearingSpec
from reb_ros.spec.validate import METHODS, build_spec

# bundled_names and METHODS stay importable from here, where they lived before: bench_speed
# --baseline runs its rows in older checkouts too. Their homes are spec/read.py and
# spec/validate.py.
__all__ = ['load_spec', 'load_spec_text', 'spec_to_dict', 'dump_spec', 'bundled_names',
           'METHODS']


def load_spec(source: str | Path) -> BearingSpec:
    """
    Load a bearing spec from a bundled name or a YAML file.

    Parameters
    ----------
    source : str or pathlib.Path
        A bundled name or a YAML path, read by :func:`~reb_ros.spec.read.read_spec_source`.

    Returns
    -------
    BearingSpec
        The validated spec.

    Raises
    ------
    SpecError
        The name is unknown, the file cannot be read, or its content is invalid.

    """
    text, origin = read_spec_source(source)
    return load_spec_text(text, origin=origin)


def load_spec_text(text: str, origin: str = '<string>') -> BearingSpec:
    """
    Parse and validate a bearing spec given as YAML text.

    Parameters
    ----------
    text : str
        YAML text, read with :func:`~reb_ros.spec.read.yaml_load`.
    origin : str
        Where the text comes from (a file name); it starts every error message.

    Returns
    -------
    BearingSpec
        The validated spec; ``housing.damping`` of a flexible housing defaults to zeros.

    Raises
    ------
    SpecError
        YAML syntax error, a top level that is not a mapping, or an invalid spec.

    """
    return build_spec(yaml_load(text, origin), origin)


def spec_to_dict(spec: BearingSpec) -> dict:
    """
    Convert a spec to plain YAML-able data: the effective spec.

    Parameters
    ----------
    spec : BearingSpec
        A spec (normally from :func:`load_spec`).

    Returns
    -------
    dict
        Every field with its value, defaults included, nested sections as dicts, tuples as
        lists. Optional fields whose default is derived later by the model (masses, widths,
        rim diameters) stay ``None``.

    """
    return _plain(spec)


def dump_spec(spec: BearingSpec) -> str:
    """
    Write a spec as YAML text; ``load_spec_text(dump_spec(s)) == s``.

    Parameters
    ----------
    spec : BearingSpec
        The spec to write.

    Returns
    -------
    str
        YAML text of :func:`spec_to_dict`, keys in schema order.

    """
    body = yaml.dump(spec_to_dict(spec), Dumper=_Dumper, sort_keys=False,
                     default_flow_style=False, width=1000)
    return '# Effective bearing specification (defaults filled in), SI units.\n' + body


class _Dumper(yaml.SafeDumper):
    """Block-style mappings; a list of scalars (a matrix row) on one line."""


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flow = all(not isinstance(v, (list, dict)) for v in data)
    return dumper.represent_sequence('tag:yaml.org,2002:seq', data, flow_style=flow)


_Dumper.add_representer(list, _represent_list)


def _plain(value: typing.Any) -> typing.Any:
    if dataclasses.is_dataclass(value):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    return value
