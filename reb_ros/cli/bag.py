"""
Inspect and repair rosbag2 MCAP bags: ``reb bag info DIR`` and ``reb bag recover DIR``.

``info`` prints the topics (type, count, rate = count / bag duration), the start and duration,
the storage files and the stored run metadata (bearing spec, command line, fidelity) from
``metadata.yaml``; ``--json`` prints the same as one object. ``recover`` rebuilds the files and
``metadata.yaml`` of a bag whose writer died (originals are kept as ``*.mcap.broken``) and exits
0 once the bag is readable.
"""

from __future__ import annotations

import argparse
from datetime import datetime, timezone
import json

from ..errors import BagError
from . import add_commands

_EPOCH_2001_NS = 978_307_200 * 10**9   # stamps after this are wall-clock times, not sim time


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the commands of ``reb bag`` and their arguments."""
    commands = add_commands(parser, 'bag_command')
    info = commands.add_parser('info', help='topics, counts, rates, files and run metadata',
                               description='Summarise a bag from its metadata.yaml.')
    info.add_argument('bag', metavar='DIR', help='bag directory')
    info.add_argument('--json', action='store_true', help='print one JSON object')
    info.add_argument('--spec', action='store_true',
                      help='print only the stored bearing spec (YAML)')
    recover = commands.add_parser('recover', help='make the bag of a crashed writer readable',
                                  description='Rebuild the MCAP files and metadata.yaml of a '
                                              'bag whose writer died; originals are kept as '
                                              '*.mcap.broken.')
    recover.add_argument('bag', metavar='DIR', help='bag directory')


def _start_text(start_ns: int) -> str:
    # The integer nanoseconds of the file, and their seconds by integer arithmetic: a float
    # has 15-16 significant digits, a 2026 stamp in ns has 19.
    sign, ns = ('-', -start_ns) if start_ns < 0 else ('', start_ns)
    text = f'{start_ns} ns ({sign}{ns // 10**9}.{ns % 10**9:09d} s'
    if start_ns >= _EPOCH_2001_NS:
        when = datetime.fromtimestamp(start_ns / 1e9, tz=timezone.utc)
        text += f', {when.isoformat(timespec="milliseconds")}'
    return text + ')'


def _size_text(size: int) -> str:
    if size < 0:
        return 'missing'
    for unit, scale in (('GB', 1e9), ('MB', 1e6), ('kB', 1e3)):
        if size >= scale:
            return f'{size / scale:.1f} {unit}'
    return f'{size} B'


def _print_info(summary: object) -> None:
    state = 'complete' if summary.complete else (
        f'NOT FINISHED (its writer died or is running; run: reb bag recover {summary.path})')
    run = summary.run_metadata
    rows = [
        ('bag', f'{summary.path}  [{state}]'),
        ('start', _start_text(summary.start_ns)),
        ('duration', f'{summary.duration_s:.6f} s'),
        ('messages', f'{summary.message_count} in {len(summary.files)} file(s)'),
        ('spec', summary.spec_name or '-'),
        ('fidelity', run.fidelity or '-'),
        ('command', run.command_line or '-'),
    ]
    if run.sample_rate_hz is not None:
        rows.append(('sample rate', f'{run.sample_rate_hz:g} Hz'))
    for key, value in rows:
        print(f'{key + ":":<13}{value}')
    rates = summary.rates_hz
    print('topics:')
    width = max((len(t) for t in summary.topics), default=0)
    type_width = max((len(m) for m, _ in summary.topics.values()), default=0)
    for topic, (msgtype, count) in summary.topics.items():
        rate = rates[topic]
        rate_text = '-' if rate != rate else f'{rate:.3f} Hz'
        print(f'  {topic:<{width}}  {msgtype:<{type_width}}  {count:>10}  {rate_text:>14}')
    print('files:')
    for f in summary.files:
        flag = '' if f.complete else '  (unfinished)'
        print(f'  {f.name}  {_size_text(f.size_bytes):>9}  {f.message_count:>10} messages  '
              f'{f.duration_ns / 1e9:.3f} s from {f.start_ns / 1e9:.3f} s{flag}')


def run(args: argparse.Namespace) -> int:
    """Run ``reb bag info`` or ``reb bag recover``; a BagError if the bag stays unreadable."""
    from ..io import check_bag, describe_bag, recover_bag

    if args.bag_command == 'info':
        summary = describe_bag(args.bag)
        if args.spec:
            text = summary.run_metadata.spec
            if not text:
                raise BagError(f'The bag {str(summary.path)!r} stores no bearing spec.')
            print(text, end='' if text.endswith('\n') else '\n')
        elif args.json:
            print(json.dumps(summary.as_dict(), indent=2))
        else:
            _print_info(summary)
        return 0
    report = recover_bag(args.bag)
    print(report.describe())
    summary = check_bag(args.bag)
    print(f'readable: {summary.message_count} messages, {summary.duration_s:.3f} s, '
          f'{len(summary.files)} file(s)')
    return 0
