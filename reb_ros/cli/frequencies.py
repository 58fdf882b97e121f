"""
Print the kinematic fault frequencies of a bearing at a shaft speed.

The inner ring turns, the outer ring is fixed; the pitch diameter is (d_i + d_o) / 2 of the
spec's raceways and the contact angle defaults to the free contact angle of its geometry
(paper eqs. 11-13). ``--json`` prints one flat object with shaft_hz, ftf_hz, bpfo_hz,
bpfi_hz, bsf_hz and bsf2_hz.
"""

from __future__ import annotations

import argparse
import json
import math

from .. import defaults as D
from ..errors import ModelError
from ..spec import fault_frequencies, load_spec

JSON_KEYS = ('shaft_hz', 'ftf_hz', 'bpfo_hz', 'bpfi_hz', 'bsf_hz', 'bsf2_hz')

_ROWS = (
    ('shaft_hz', 'shaft (inner ring)'),
    ('ftf_hz', 'FTF (cage)'),
    ('bpfo_hz', 'BPFO (outer race)'),
    ('bpfi_hz', 'BPFI (inner race)'),
    ('bsf_hz', 'BSF (ball spin)'),
    ('bsf2_hz', '2xBSF (ball defect)'),
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``reb frequencies``."""
    parser.add_argument('bearing', metavar='BEARING',
                        help='bundled bearing name (e.g. er16k) or path of a YAML spec')
    parser.add_argument('--speed-rpm', type=float, required=True, metavar='N',
                        help='inner-ring speed (rpm), >= 0')
    parser.add_argument('--contact-angle-deg', type=float, default=None, metavar='A',
                        help='contact angle (degrees); default: free contact angle of the spec')
    parser.add_argument('--json', action='store_true',
                        help='print one JSON object with the six frequencies (Hz)')


def run(args: argparse.Namespace) -> int:
    """Run ``reb frequencies``; a ModelError for a speed or angle out of range."""
    speed_rpm = args.speed_rpm
    if not (math.isfinite(speed_rpm) and speed_rpm >= 0.0):
        msg = f'--speed-rpm {speed_rpm!r} must be a finite, non-negative speed in rpm.'
        raise ModelError(msg)
    contact_angle = None
    if args.contact_angle_deg is not None:
        deg = args.contact_angle_deg
        if not (math.isfinite(deg) and 0.0 <= deg < 90.0):
            msg = f'--contact-angle-deg {deg!r} must lie in [0, 90) degrees.'
            raise ModelError(msg)
        contact_angle = math.radians(deg)
    spec = load_spec(args.bearing)
    freqs = fault_frequencies(spec, speed_rpm * D.RPM, contact_angle)
    values = freqs.as_dict()
    if args.json:
        print(json.dumps({key: values[key] for key in JSON_KEYS}))
        return 0
    print(f'{spec.name}: shaft speed {speed_rpm:g} rpm, contact angle '
          f'{math.degrees(freqs.contact_angle):.3f} deg, pitch diameter '
          f'{freqs.d_pitch * 1e3:.4f} mm (from the raceways)')
    if spec.rows > 1:
        print(f'{spec.rows} identical rows of {spec.rolling_element.count} balls: the '
              f'frequencies below hold for each row')
    print(f'{"frequency":<22}{"Hz":>12}{"order":>10}')
    for key, label in _ROWS:
        order = f'{values[key] / freqs.shaft_hz:10.4f}' if freqs.shaft_hz > 0.0 else f'{"-":>10}'
        print(f'{label:<22}{values[key]:12.4f}{order}')
    print(f'{"cage speed (rad/s)":<22}{2.0 * math.pi * freqs.ftf_hz:12.4f}')
    return 0
