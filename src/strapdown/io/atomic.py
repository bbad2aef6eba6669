"""Atomic output files whose errors name the file the user asked for.

Every writer of the package writes to a temporary file in the target folder
(``.<name>.<pid>.<hex>.tmp``) and renames it over the target when complete, so
that no partial file is ever left under the target name. An operating-system
error on the temporary file (a read-only folder, a full disk, a missing
folder) must not show that temporary name, which the user never typed:
:func:`atomic_path` and :func:`write_error` translate it into an
:class:`~strapdown.errors.InputError` naming the target::

    out/read_only/traj.csv: cannot write the file: permission denied (is the
    folder 'out/read_only' writable?)

Before any work, :func:`check_output_path` refuses an output path that cannot be
written or must not be (an existing folder, a missing folder, an unsupported
extension, one of the inputs: :func:`check_output_not_input`), naming the option.

Use::

    from strapdown.io.atomic import atomic_path, check_output_path

    check_output_path(out, "--out", suffixes=(".parquet",), inputs=[imu])

    with atomic_path("traj.parquet") as tmp:
        frame.to_parquet(tmp)          # any writer that takes a file name
"""
from __future__ import annotations

import errno
import os
import secrets
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path

from strapdown.errors import InputError, OptionError

__all__ = ["PLOT_SUFFIXES", "atomic_path", "check_output_not_input", "check_output_path",
           "save_figure", "temporary_name", "write_error"]

#: File extensions of the plots the commands write (``--plot``): formats every
#: matplotlib backend writes.
PLOT_SUFFIXES = (".png", ".pdf", ".svg")

_REASONS = {
    errno.EACCES: "permission denied (is the folder '{folder}' writable?)",
    errno.EPERM: "permission denied (is the folder '{folder}' writable?)",
    errno.EROFS: "the folder '{folder}' is on a read-only file system",
    errno.ENOSPC: "no space left on the device",
    errno.EDQUOT: "disk quota exceeded",
    errno.ENOENT: "the folder '{folder}' does not exist",
    errno.ENOTDIR: "'{folder}' is not a folder",
    errno.EISDIR: "the target is a folder",
    errno.ENAMETOOLONG: "the file name is too long",
}


def temporary_name(target: str | os.PathLike) -> Path:
    """A fresh temporary name beside ``target``: ``.<name>.<pid>.<hex>.tmp`` (hidden,
    same folder, hence same file system: :func:`os.replace` is atomic)."""
    t = Path(os.fspath(target))
    return t.parent / f".{t.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp"


def write_error(target: str | os.PathLike, exc: OSError) -> InputError:
    """The :class:`InputError` for an ``OSError`` raised while writing ``target`` (or its
    temporary file): it names ``target`` and the reason, never the temporary name.

    Examples
    --------
    >>> import errno
    >>> str(write_error("ro/out.csv", PermissionError(errno.EACCES, "Permission denied",
    ...                                               "ro/.out.csv.1.ab.tmp")))
    "ro/out.csv: cannot write the file: permission denied (is the folder 'ro' writable?)"
    """
    name = os.fspath(target)
    folder = os.path.dirname(name) or "."
    reason = _REASONS.get(exc.errno)
    if reason is None:
        # the OS text (lower case), else the exception's own message, else its class
        reason = (exc.strerror.lower() if exc.strerror else
                  " ".join(str(exc).split()) or exc.__class__.__name__.lower())
    return InputError(f"cannot write the file: {reason.format(folder=folder)}", file=name)


def _about(exc: OSError, *names: str | os.PathLike) -> bool:
    """Whether ``exc`` concerns one of ``names`` (or names no file: a write, a sync)."""
    files = [f for f in (exc.filename, getattr(exc, "filename2", None)) if f is not None]
    wanted = {os.path.abspath(os.fspath(n)) for n in names}
    return not files or any(os.path.abspath(os.fspath(f)) in wanted for f in files
                            if isinstance(f, (str, bytes, os.PathLike)))


@contextmanager
def atomic_path(target: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it over ``target`` on success.

    On any exception in the block the temporary file is removed and ``target``
    is untouched (an older file stays as it was). An ``OSError`` on the temporary
    file or the target (opening, writing, syncing, renaming) becomes an
    :class:`~strapdown.errors.InputError` naming ``target`` (:func:`write_error`);
    other exceptions (and an ``OSError`` about another file) pass unchanged.

    Parameters
    ----------
    target
        The file the user asked for.

    Yields
    ------
    pathlib.Path
        The temporary file to write (not yet created).
    """
    name = os.fspath(target)
    folder = Path(os.path.dirname(name) or ".")
    if not folder.is_dir():
        raise InputError(f"cannot write the file: the folder '{folder}' does not exist",
                         file=name)
    tmp = temporary_name(name)
    try:
        yield tmp
        os.replace(tmp, name)
    except OSError as exc:
        with suppress(OSError):
            os.unlink(tmp)
        if not _about(exc, tmp, name):
            raise                    # e.g. an input file read inside the block
        raise write_error(name, exc) from None
    except BaseException:
        with suppress(OSError):
            os.unlink(tmp)
        raise
    with suppress(OSError, AttributeError):     # make the rename durable (POSIX)
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)


def check_output_path(path: str | os.PathLike | None, option: str = "--out", *,
                      suffixes: Sequence[str] | None = None,
                      inputs: Iterable[str | os.PathLike | None] = (),
                      what: str = "file") -> None:
    """Refuse, before any work, an output path that cannot or must not be written.

    The checks, in order: the path is not an existing folder; its folder exists and
    is a folder (and is writable, where the process can tell); its extension is one of
    ``suffixes`` (case-insensitive; a missing extension is refused too, since a writer
    would otherwise append one the user did not type); it is not one of ``inputs``
    (:func:`check_output_not_input`).

    Parameters
    ----------
    path
        The output file the user asked for (``None``: nothing to check).
    option
        The option (or argument) that named it, shown in the message.
    suffixes
        Allowed extensions with the dot (e.g. :data:`PLOT_SUFFIXES`); ``None``: any.
    inputs
        The input files of the command (``None`` entries ignored).
    what
        What is written there, for the message (``"plot"``, ``"TOML file"``).

    Raises
    ------
    OptionError
        ``option '--plot': out/: is a folder; expected a plot file name (.png, .pdf,
        .svg)``.

    Examples
    --------
    >>> check_output_path("fig.jpg", "--plot", suffixes=PLOT_SUFFIXES, what="plot file")
    Traceback (most recent call last):
    ...
    strapdown.errors.OptionError: option '--plot': fig.jpg: unsupported extension \
'.jpg'; expected a plot file name ending in .png, .pdf or .svg
    """
    if path is None:
        return
    name = os.fspath(path)
    target = Path(name)
    ends = ""
    if suffixes:
        listed = [s.lower() for s in suffixes]
        ends = " ending in " + (listed[0] if len(listed) == 1 else
                                ", ".join(listed[:-1]) + " or " + listed[-1])
    if not name or name.endswith(("/", os.sep)) or target.is_dir():
        raise OptionError(f"{name}: is a folder; expected a {what} name{ends}", option)
    folder = target.parent
    if not folder.exists():
        raise OptionError(f"{name}: the folder '{folder}' does not exist; create it first "
                          f"or choose another {what} name", option)
    if not folder.is_dir():
        raise OptionError(f"{name}: '{folder}' is not a folder; expected a {what} name",
                          option)
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OptionError(f"{name}: the folder '{folder}' is not writable; choose another "
                          f"{what} name", option)
    if suffixes:
        ext = target.suffix.lower()
        if ext not in listed:
            found = f"unsupported extension '{target.suffix}'" if ext else "no extension"
            raise OptionError(f"{name}: {found}; expected a {what} name{ends}", option)
    check_output_not_input(name, inputs, option)


def _same(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    try:
        return a.resolve() == b.resolve()
    except (OSError, RuntimeError):      # a symbolic-link loop: the reader reports it
        return os.path.abspath(a) == os.path.abspath(b)


def check_output_not_input(out: str | os.PathLike | None,
                           inputs: Iterable[str | os.PathLike | None],
                           option: str = "--out") -> None:
    """Refuse an output path that is one of the inputs (writing it would destroy it).

    Equal after :meth:`pathlib.Path.resolve` (symbolic links, ``..``), or the same
    file by :func:`os.path.samefile` (hard links) when both exist.

    Raises
    ------
    OptionError
        ``option '--out': ... is the input --imu file ...``.
    """
    if out is None:
        return
    o = Path(out)
    for inp in inputs:
        if inp is None:
            continue
        if _same(o, Path(inp)):
            raise OptionError(f"{os.fspath(out)} is an input file ({os.fspath(inp)}): choose "
                              "another output name (the input is never overwritten)", option)


def save_figure(fig, path: str | os.PathLike, dpi: int = 100, option: str = "--plot") -> str:
    """Save a matplotlib figure atomically; returns ``path`` as given.

    The format is the extension of ``path`` (one of :data:`PLOT_SUFFIXES`, checked by
    :func:`check_output_path` first), written to a temporary file beside it and renamed
    (:func:`atomic_path`): no partial plot, no plot under another name (matplotlib
    would append ``.png`` to a name without extension), an ``OSError`` naming ``path``.

    Raises
    ------
    OptionError
        ``path`` is a folder, in a missing folder or has another extension.
    InputError
        The file cannot be written (read-only folder, full disk).
    """
    check_output_path(path, option, suffixes=PLOT_SUFFIXES, what="plot file")
    fmt = Path(os.fspath(path)).suffix.lower().lstrip(".")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi)
    return os.fspath(path)
