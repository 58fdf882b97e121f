"""
Locate the configuration files bundled with reb_ros.

An installed package carries a copy of the repository's ``config/`` directory as
``reb_ros/_config`` (setup.py's ``build_py`` hook puts it there). A source checkout or an
editable install has no such copy; there the repository's ``config/`` is used.
"""

from importlib import resources
import pathlib

_REPO_CONFIG = pathlib.Path(__file__).resolve().parent.parent / 'config'


def config_dir() -> pathlib.Path:
    """
    Return the directory holding the bundled configuration.

    Returns
    -------
    pathlib.Path
        ``reb_ros/_config`` of the installed package when it exists, otherwise ``config/``
        of the repository this module was loaded from. The path may not exist when neither
        is present.

    """
    bundled = resources.files('reb_ros').joinpath('_config')
    if isinstance(bundled, pathlib.Path) and bundled.is_dir():
        return bundled
    return _REPO_CONFIG


def bundled_bearing(name: str) -> pathlib.Path | None:
    """
    Return the path of the bundled bearing spec called ``name``.

    Parameters
    ----------
    name : str
        Spec name without directory or suffix, for example ``'er16k'``.

    Returns
    -------
    pathlib.Path or None
        ``<config_dir>/bearings/<name>.yaml`` if that file exists, else None (also for a name
        that contains a path separator or is empty).

    """
    if not name or pathlib.PurePath(name).name != name or name in ('.', '..'):
        return None
    path = config_dir() / 'bearings' / f'{name}.yaml'
    return path if path.is_file() else None
