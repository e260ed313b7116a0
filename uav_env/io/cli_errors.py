"""One way for every console command to report a user's error: one line on stderr naming the cause, exit status 2
(as argparse does for bad arguments), no traceback; and a check of each output path before the work starts."""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable
from pathlib import Path

USER_ERRORS: tuple[type[BaseException], ...] = (ValueError, OSError, ImportError)
"""What a console command reports as one line (bad values, unreadable or unwritable files, a missing extra)."""


def one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line (newlines folded), prefixed by its type where the message alone is empty."""
    text = " ".join(str(exc).split())
    return text or type(exc).__name__


def user_errors_exit_2(prog: str) -> Callable[[Callable[..., int]], Callable[..., int]]:
    """Decorator for a console ``main(argv) -> int``: a :data:`USER_ERRORS` exception becomes
    ``"<prog>: error: <message>"`` on stderr and exit status 2; Ctrl-C becomes ``"<prog>: interrupted"`` and exit
    status 130 (the shell's code for SIGINT); anything else (a bug) keeps its traceback."""

    def deco(main: Callable[..., int]) -> Callable[..., int]:
        @functools.wraps(main)
        def wrapped(*args: object, **kwargs: object) -> int:
            try:
                return main(*args, **kwargs)
            except USER_ERRORS as exc:
                print(f"{prog}: error: {one_line(exc)}", file=sys.stderr)
                return 2
            except KeyboardInterrupt:
                print(f"{prog}: interrupted", file=sys.stderr)
                return 130

        return wrapped

    return deco


def check_writable(path: str | os.PathLike[str], flag: str, *, directory: bool = False) -> Path:
    """Raise ``ValueError`` naming ``flag`` and ``path`` unless ``path`` can be written (as a file, or as a directory
    when ``directory``): found before minutes of work, not after. Creates nothing."""
    target = Path(path)
    if target.exists():
        if directory and not target.is_dir():
            raise ValueError(f"{flag} {str(target)!r} exists and is not a directory")
        if not directory and target.is_dir():
            raise ValueError(f"{flag} {str(target)!r} is a directory, not a file")
        if not os.access(target, os.W_OK):
            raise ValueError(f"{flag} {str(target)!r} is not writable")
        return target
    parent = target.parent
    while not parent.exists():  # the nearest existing ancestor must allow creating what is missing
        if parent == parent.parent:
            break
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"{flag} {str(target)!r}: {str(parent)!r} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"{flag} {str(target)!r}: the directory {str(parent)!r} is not writable")
    return target
