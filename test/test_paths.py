"""Bundled configuration is found from the installed package and from a checkout."""

import os
import pathlib
import sys

import pytest

import reb_ros
from reb_ros import _paths

REPO_CONFIG = pathlib.Path(__file__).resolve().parent.parent / 'config'
INSTALLED = os.environ.get('REB_ROS_TEST_INSTALLED') == '1'


@pytest.mark.skipif(not (REPO_CONFIG / 'bearings' / 'er16k.yaml').is_file(),
                    reason='config/bearings/er16k.yaml is not in the repository yet')
def test_er16k_is_bundled():
    path = _paths.bundled_bearing('er16k')
    assert path is not None and path.is_file()
    assert path.read_bytes() == (REPO_CONFIG / 'bearings' / 'er16k.yaml').read_bytes()


def test_unknown_or_unsafe_names_are_not_found():
    assert _paths.bundled_bearing('no_such_bearing') is None
    assert _paths.bundled_bearing('../package') is None
    assert _paths.bundled_bearing('') is None


@pytest.mark.skipif(not INSTALLED, reason='REB_ROS_TEST_INSTALLED=1 is set by `make test`')
def test_make_test_uses_the_installed_package():
    site = pathlib.Path(reb_ros.__file__).resolve().parent
    assert pathlib.Path(sys.prefix).resolve() in site.parents, site
    assert _paths.config_dir() == site / '_config'
    repo = sorted(p.relative_to(REPO_CONFIG) for p in REPO_CONFIG.rglob('*.yaml'))
    bundled = sorted(p.relative_to(site / '_config') for p in (site / '_config').rglob('*.yaml'))
    assert bundled == repo, 'reb_ros/_config is out of date: run make venv'
    share = pathlib.Path(sys.prefix) / 'share'
    assert (share / 'ament_index' / 'resource_index' / 'packages' / 'reb_ros').is_file()
    assert (share / 'reb_ros' / 'package.xml').is_file()
    installed = sorted(p.relative_to(share / 'reb_ros' / 'config')
                       for p in (share / 'reb_ros' / 'config').rglob('*.yaml'))
    assert installed == repo
