"""
Bearing specifications: schema, reading, validation, loading and kinematic fault frequencies.

``load_spec('er16k')`` gives a validated :class:`BearingSpec`; ``fault_frequencies`` gives the
no-slip frequencies of its own geometry. The modules: :mod:`~reb_ros.spec.schema` (the frozen
dataclasses), :mod:`~reb_ros.spec.read` (YAML, bundled names, spec files),
:mod:`~reb_ros.spec.build` (YAML data to dataclasses, key by key),
:mod:`~reb_ros.spec.validate` (the rules), :mod:`~reb_ros.spec.load` (read + validate, and
dump), :mod:`~reb_ros.spec.kinematics`.
"""

from reb_ros.spec.kinematics import (
    FaultFrequencies,
    fault_frequencies,
    free_contact_angle,
    row_fault_frequencies,
)
from reb_ros.spec.load import dump_spec, load_spec, load_spec_text, spec_to_dict
from reb_ros.spec.read import bundled_names, yaml_load
from reb_ros.spec.schema import BearingSpec
from reb_ros.spec.validate import METHODS, build_spec

__all__ = [
    'BearingSpec',
    'build_spec',
    'bundled_names',
    'dump_spec',
    'fault_frequencies',
    'FaultFrequencies',
    'free_contact_angle',
    'load_spec',
    'load_spec_text',
    'METHODS',
    'row_fault_frequencies',
    'spec_to_dict',
    'yaml_load',
]
