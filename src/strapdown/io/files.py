"""Reading a whole input file, with the one-line errors of :mod:`strapdown.io`."""
from __future__ import annotations

import os
from pathlib import Path

from strapdown.errors import InputError

__all__ = ["read_bytes"]


def read_bytes(path: str | os.PathLike, what: str = "file") -> bytes:
    """The bytes of ``path``; a missing file, a folder or an OS error is an
    :class:`InputError` naming the file (``what``: the kind of file expected, for the
    messages, e.g. ``"IMU log"``)."""
    name = os.fspath(path)
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise InputError(f"{what} not found", file=name) from None
    except IsADirectoryError:
        raise InputError(f"is a directory; expected a {what}", file=name) from None
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror or exc}", file=name) from None
