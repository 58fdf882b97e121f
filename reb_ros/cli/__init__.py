"""
The ``reb`` command: one sub-command (verb) per module of this package.

Each verb module in :data:`VERBS` has the shape of a ros2cli verb: a docstring whose first
line is the verb's help (the rest is its description), ``add_arguments(parser)``, which adds
the verb's arguments to its :class:`argparse.ArgumentParser`, and ``run(args) -> int``, which
runs it with the parsed :class:`argparse.Namespace` and returns the exit status (0 on
success); a failure is raised as a :class:`~reb_ros.errors.RebError` and printed by
:func:`main` as one line. A verb whose module is absent is skipped.
"""

from __future__ import annotations

import argparse
import ast
import importlib
import importlib.util
import os
import sys
from types import ModuleType
from typing import Sequence

from reb_ros import __version__
from reb_ros.errors import RebError

__all__ = ['main', 'build_parser', 'add_commands', 'VERBS']

#: Exit status after stdout's reader went away: 128 + SIGPIPE, as a shell reports a tool
#: killed by it.
SIGPIPE_STATUS = 141

VERBS = ['simulate', 'frequencies', 'analyze', 'node', 'monitor', 'topic', 'service', 'param',
         'bag', 'sweep', 'dataset']


def add_commands(parser: argparse.ArgumentParser, dest: str) -> argparse._SubParsersAction:
    """
    Add the sub-commands of a verb that has several (``reb topic list``, ``reb bag info``).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The verb's parser.
    dest : str
        Attribute of the parsed arguments that names the command given.

    Returns
    -------
    argparse._SubParsersAction
        Add each command with its ``add_parser``; one of them is required.

    """
    commands = parser.add_subparsers(title='commands', dest=dest, metavar='COMMAND')
    commands.required = True
    return commands


def _verb_module(verb: str) -> ModuleType | None:
    name = f'{__name__}.{verb}'
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as exc:
        # Only the verb's own absence is skipped; a missing dependency of a verb is a bug.
        if exc.name == name:
            return None
        raise


def _first_line(doc: str | None) -> str:
    for line in (doc or '').splitlines():
        if line.strip():
            return line.strip()
    return ''


def _source_summary(verb: str) -> str | None:
    """
    Return a verb's help line from its module's source, without importing it.

    None when the module is absent. The verbs import numpy, scipy, numba or rclpy; reading the
    docstring instead keeps ``reb node`` from paying for the other verbs' imports (about 1.1 s
    of its start-up, docs/performance.md).
    """
    spec = importlib.util.find_spec(f'{__name__}.{verb}')
    if spec is None:
        return None
    if spec.origin is None or not spec.origin.endswith('.py'):
        module = _verb_module(verb)
        return None if module is None else _first_line(module.__doc__)
    with open(spec.origin, encoding='utf-8') as f:
        return _first_line(ast.get_docstring(ast.parse(f.read())))


def _chosen_verb(argv: Sequence[str]) -> str | None:
    """Return the verb that argv names (its first argument that is not an option), if any."""
    for token in argv:
        if not token.startswith('-'):
            return token if token in VERBS else None
    return None


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """
    Build the argument parser with every verb whose module exists.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments the parser will be given. With them, only the verb they name is
        imported and given its arguments; the others are listed with their help line, read
        from their source. Without them, every verb is imported.

    Returns
    -------
    argparse.ArgumentParser
        The ``reb`` parser; each sub-parser carries its module as the ``_verb`` default.

    """
    parser = argparse.ArgumentParser(
        prog='reb', description='Rolling element bearing simulation and analysis.')
    parser.add_argument('--version', action='version', version=f'reb {__version__}')
    verbs = parser.add_subparsers(title='verbs', dest='verb', metavar='VERB')
    verbs.required = True
    chosen = None if argv is None else _chosen_verb(argv)
    for verb in VERBS:
        if argv is not None and verb != chosen:
            summary = _source_summary(verb)
            if summary is not None:
                verbs.add_parser(verb, help=summary)
            continue
        module = _verb_module(verb)
        if module is None:
            continue
        summary = _first_line(module.__doc__)
        sub = verbs.add_parser(verb, help=summary, description=module.__doc__,
                               formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(sub)
        sub.set_defaults(_verb=module)
    return parser


def main(argv: list[str] | None = None) -> int:
    """
    Run the ``reb`` command line.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 success, 1 a :class:`RebError` (printed as one line on stderr),
        2 a usage error, 130 interrupted, 141 stdout closed by its reader (as SIGPIPE).

    """
    if argv is None:
        argv = sys.argv[1:]
    try:
        parser = build_parser(argv)
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:
            # argparse exits 2 on usage errors and 0 after --help / --version.
            return exc.code if isinstance(exc.code, int) else 2
        status = args._verb.run(args)
        return int(status or 0)
    except RebError as exc:
        message = ' '.join(str(exc).split()) or type(exc).__name__
        print(f'reb: error: {message}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print('reb: interrupted', file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of stdout went away (``reb topic echo ... | head``): stop quietly like a
        # Unix tool killed by SIGPIPE, and point stdout at /dev/null so that the interpreter's
        # final flush does not report the same broken pipe again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return SIGPIPE_STATUS
