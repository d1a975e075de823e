"""Command line: ``python -m rik solve | drift | sweep | bench``.

Errors in what the user gave (files, numbers, options) end the program with status 2 and one
line on stderr; results go to stdout (``--json`` keeps stdout to one JSON document).
"""
from __future__ import annotations

import os
import sys
import warnings

from ..beyond.optimal import OptimalError
from ..beyond.sweep import SweepError, SweepWarning
from ..core.band import StartError
from ..core.newton import NewtonError
from ..core.paths import PathError
from ..core.result import LoopError
from ..core.setups import ReachError
from .arguments import UsageError, _error_text
from .parser import _check_args, _join_q0, build_parser


class _Stdout:
    """sys.stdout while :func:`main` runs: the stream itself, noting a write to it that fails
    (a file on a full disk), so that only that failure is reported as the output's."""

    def __init__(self, stream):
        self.stream, self.failure = stream, None

    def _call(self, name, *args):
        try:
            return getattr(self.stream, name)(*args)
        except BrokenPipeError:  # the reader left: main's own handler ends quietly
            raise
        except OSError as exc:
            self.failure = exc
            raise

    def write(self, text):
        return self._call("write", text)

    def flush(self):
        return self._call("flush")

    def __getattr__(self, name):
        return getattr(self.stream, name)

def main(argv=None) -> int:
    if sys.stdout is None:  # started with its standard output closed (>&-)
        print("rik: error: the standard output is closed; give the command somewhere to print",
              file=sys.stderr)
        return 2
    stdout = sys.stdout = _Stdout(sys.stdout)
    try:
        return _main(argv, stdout)
    finally:
        if sys.stdout is stdout:
            sys.stdout = stdout.stream

def _main(argv, stdout) -> int:
    try:
        with warnings.catch_warnings():
            # a numerical warning means a NaN or an overflow somewhere: an error, not a note
            warnings.simplefilter("error", RuntimeWarning)
            args = build_parser().parse_args(_join_q0(argv))
            _check_args(args)
            status = args.func(args) or 0  # 2: a part of the result failed, and said so
            sys.stdout.flush()  # a closed pipe shows here, inside the handler below
    except (UsageError, PathError, StartError, ReachError, NewtonError, OptimalError,
            LoopError, SweepError, ValueError) as exc:
        print(f"rik: error: {_error_text(exc)}", file=sys.stderr)
        return 2
    except RuntimeWarning as exc:
        print(f"rik: error: numerical failure ({exc}); no result is given", file=sys.stderr)
        return 2
    except SweepWarning as exc:  # raised, not shown, under python -W error: it stops the sweep
        print(f"rik: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader left (``| head``): stop quietly, and keep Python's exit flush from failing
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except KeyboardInterrupt:
        print("rik: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:
        if exc is not stdout.failure:
            raise
        # stdout is a file on a full disk (``> loop.json``), over its quota, ...: one line,
        # and keep Python's exit flush from failing (and printing) once more
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        print(f"rik: error: cannot write the standard output ({exc.strerror or exc}); what "
              "it holds is incomplete", file=sys.stderr)
        return 2
    return status
