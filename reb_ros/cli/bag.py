"""
Inspect and repair rosbag2 MCAP bags: ``reb bag info DIR`` and ``reb bag recover DIR``.

``info`` prints the topics (type, count, rate = count / bag duration), the start and duration,
the storage files and the stored run metadata (bearing spec, command line, fidelity) from
``metadata.yaml``; ``--json`` prints the same as one object. On a truncated bag (a storage file
without its MCAP summary and footer: its writer died) ``info`` prints instead the counts its
complete chunks hold, marked as such (``metadata.yaml``'s are stale), names the unfinished
files and ``reb bag recover DIR``, and exits 1; ``--json`` then has ``"truncated": true``,
``truncated_files``, ``recover_command`` and ``stale_metadata_counts``. ``recover`` rebuilds the
files and ``metadata.yaml`` of a bag whose writer died (originals are kept as
``*.mcap.broken``) and exits 0 once the bag is readable.
"""

from __future__ import annotations

import argparse
from datetime import datetime, timezone
import json
import shlex
from typing import Optional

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


def _recover_command(summary: object) -> str:
    return f'reb bag recover {shlex.quote(str(summary.path))}'


def _readable(summary: object) -> Optional[dict[str, tuple[str, int]]]:
    """
    Return topic -> (type, count) of a truncated bag's complete chunks; None if it is complete.

    Every topic of ``metadata.yaml`` is listed, with 0 where no complete chunk holds one.
    """
    from ..io import readable_topics

    if not summary.truncated_files:
        return None
    try:
        found = readable_topics(summary.path)
    except BagError:
        found = {}
    counts = {t: (msgtype, 0) for t, (msgtype, _) in summary.topics.items()}
    counts.update(found)
    return counts


def _truncated_error(summary: object) -> BagError:
    states = [f'{f.name} ' + ('is missing' if f.size_bytes < 0 else
                              'lacks its MCAP summary and footer')
              for f in summary.files if not f.complete]
    message = (f'The bag {str(summary.path)!r} is truncated: {", ".join(states)} (its writer '
               'died or is still writing), so the counts of metadata.yaml are stale. Run: '
               + _recover_command(summary))
    return BagError(message)


def _info_dict(summary: object, readable: Optional[dict[str, tuple[str, int]]]) -> dict:
    """``summary.as_dict()``; for a truncated bag, with the counts of its complete chunks."""
    info = summary.as_dict()
    if readable is None:
        return info
    info['stale_metadata_counts'] = {
        'message_count': info['message_count'],
        'topics': {t: v['count'] for t, v in info['topics'].items()}}
    info['message_count'] = sum(n for _, n in readable.values())
    info['topics'] = {t: {'type': msgtype, 'count': n, 'rate_hz': None}
                      for t, (msgtype, n) in readable.items()}
    info['recover_command'] = _recover_command(summary)
    return info


def _print_info(summary: object, readable: Optional[dict[str, tuple[str, int]]]) -> None:
    if readable is None:
        state = 'complete' if summary.complete else 'no storage file'
        messages = f'{summary.message_count} in {len(summary.files)} file(s)'
        duration = f'{summary.duration_s:.6f} s'
        topics, rates = summary.topics, summary.rates_hz
    else:
        state = (f'TRUNCATED: {", ".join(summary.truncated_files)} unfinished (its writer died '
                 f'or is running; run: {_recover_command(summary)})')
        messages = (f'{sum(n for _, n in readable.values())} readable from complete chunks in '
                    f'{len(summary.files)} file(s) (metadata.yaml says {summary.message_count}, '
                    'stale)')
        duration = f'{summary.duration_s:.6f} s (metadata.yaml, stale)'
        topics, rates = readable, {t: float('nan') for t in readable}
    run = summary.run_metadata
    rows = [
        ('bag', f'{summary.path}  [{state}]'),
        ('start', _start_text(summary.start_ns)),
        ('duration', duration),
        ('messages', messages),
        ('spec', summary.spec_name or '-'),
        ('fidelity', run.fidelity or '-'),
        ('command', run.command_line or '-'),
    ]
    if run.sample_rate_hz is not None:
        rows.append(('sample rate', f'{run.sample_rate_hz:g} Hz'))
    for key, value in rows:
        print(f'{key + ":":<13}{value}')
    print('topics:' if readable is None else
          'topics (messages readable from complete chunks; rates after recovery):')
    width = max((len(t) for t in topics), default=0)
    type_width = max((len(m) for m, _ in topics.values()), default=0)
    for topic, (msgtype, count) in topics.items():
        rate = rates[topic]
        rate_text = '-' if rate != rate else f'{rate:.3f} Hz'
        print(f'  {topic:<{width}}  {msgtype:<{type_width}}  {count:>10}  {rate_text:>14}')
    print('files:')
    for f in summary.files:
        flag = '' if f.complete else '  (unfinished: count stale)'
        print(f'  {f.name}  {_size_text(f.size_bytes):>9}  {f.message_count:>10} messages  '
              f'{f.duration_ns / 1e9:.3f} s from {f.start_ns / 1e9:.3f} s{flag}')


def run(args: argparse.Namespace) -> int:
    """Run ``reb bag info`` or ``reb bag recover``; a BagError for a truncated/unreadable bag."""
    from ..io import check_bag, describe_bag, recover_bag

    if args.bag_command == 'info':
        summary = describe_bag(args.bag)
        if args.spec:
            text = summary.run_metadata.spec
            if not text:
                raise BagError(f'The bag {str(summary.path)!r} stores no bearing spec.')
            print(text, end='' if text.endswith('\n') else '\n')
            return 0
        readable = _readable(summary)
        if args.json:
            print(json.dumps(_info_dict(summary, readable), indent=2))
        else:
            _print_info(summary, readable)
        if readable is not None:
            raise _truncated_error(summary)
        return 0
    report = recover_bag(args.bag)
    print(report.describe())
    summary = check_bag(args.bag)
    print(f'readable: {summary.message_count} messages, {summary.duration_s:.3f} s, '
          f'{len(summary.files)} file(s)')
    return 0
