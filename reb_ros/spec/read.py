"""
Read YAML and bearing spec sources: the YAML dialect of reb_ros, bundled names, spec files.

Numbers in YAML: plain PyYAML (YAML 1.1) reads ``207e9`` and ``1e-6`` as *strings*;
:func:`yaml_load` adds the YAML 1.2 float forms, so ``207e9``, ``7.94e-3`` and ``207.0e+9``
are all numbers. It is the one YAML reader for every file reb_ros reads from a person (specs,
sweeps). A quoted number (``'207e9'``) stays a string.
"""

from __future__ import annotations

from pathlib import Path
import re
from typing import Any

import yaml

from reb_ros._paths import bundled_bearing, config_dir
from reb_ros.errors import RebError, SpecError

__all__ = ['yaml_load', 'bundled_names', 'read_spec_source']


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads YAML 1.2 floats such as ``207e9`` (YAML 1.1 does not)."""


_Loader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+
                    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                    |[-+]?[0-9][0-9_]*\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                    |[-+]?\.(?:inf|Inf|INF)
                    |\.(?:nan|NaN|NAN))$""", re.X),
    list('-+0123456789.'))


def yaml_load(text: str, origin: str, error: type[RebError] = SpecError) -> Any:
    """
    Read YAML text with PyYAML's safe loader plus the YAML 1.2 floats (``1e-6`` a number).

    Parameters
    ----------
    text : str
        The YAML document.
    origin : str
        Where the text comes from (a file name); it starts the error message.
    error : type of RebError
        The error class raised for a syntax error (the caller's area: SpecError for specs).

    Returns
    -------
    object
        The document: plain dicts, lists, strings, numbers, booleans and None.

    Raises
    ------
    RebError
        ``error``, naming the origin, the line and column, and the problem.

    """
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        where = ''
        mark = getattr(exc, 'problem_mark', None)
        if mark is not None:
            where = f' at line {mark.line + 1}, column {mark.column + 1}'
        problem = getattr(exc, 'problem', None) or str(exc)
        msg = ' '.join(f'{origin}: YAML syntax error{where}: {problem}.'.split())
        raise error(msg) from None


def bundled_names() -> list[str]:
    """
    Return the names of the bundled bearing specs.

    Returns
    -------
    list of str
        Sorted file stems of ``<config_dir>/bearings/*.yaml``, for example ``['er16k', ...]``.

    """
    folder = config_dir() / 'bearings'
    if not folder.is_dir():
        return []
    return sorted(p.stem for p in folder.glob('*.yaml'))


def read_spec_source(source: str | Path) -> tuple[str, str]:
    """
    Read the YAML text of a bearing spec from a bundled name or a file.

    Parameters
    ----------
    source : str or pathlib.Path
        A bundled name (case-insensitive, e.g. ``'er16k'``) or the path of a YAML file.

    Returns
    -------
    text, origin : str
        The file's text and its path (the origin of later error messages).

    Raises
    ------
    SpecError
        The name is unknown, or the file does not exist or cannot be read.

    """
    if isinstance(source, str) and not source.strip():
        raise SpecError('The bearing source is empty; give a bundled name or a YAML path.')
    path = Path(source)
    text = str(source)
    looks_like_path = isinstance(source, Path) or path.suffix.lower() in ('.yaml', '.yml') \
        or '/' in text or '\\' in text
    if not path.is_file():
        if looks_like_path:
            msg = f'The bearing spec file {text!r} does not exist or is not a file.'
            raise SpecError(msg)
        bundled = bundled_bearing(text.lower())
        if bundled is None:
            names = ', '.join(bundled_names()) or 'none found'
            msg = (f'{text!r} is neither a bundled bearing (bundled: {names}) nor an existing '
                   f'YAML file.')
            raise SpecError(msg)
        path = bundled
    try:
        return path.read_text(encoding='utf-8'), str(path)
    except (OSError, UnicodeDecodeError) as exc:
        msg = f'The bearing spec file {str(path)!r} cannot be read: {exc}.'
        raise SpecError(msg) from None
