"""Output files: a regular file appears whole or not at all; anything else
the user names is written to as the user means it.

- A regular file (or a new one) is written aside in the same folder, then
  renamed over the target. An existing file keeps its permissions (and, for
  root, its owner); a new one gets what an ordinary write would give.
- A symlink is followed: its target is replaced as above, the link stays.
- A FIFO, a device (``/dev/null``, ``/dev/full``) or ``-`` (standard output)
  is written through: the content is made in a temporary file first (so a
  failure while making it writes nothing), then copied to it.
- A failing write (no space left, ``/dev/full``) is one `OutputError`.
- The temporary file goes on any exception, SIGINT and SIGTERM included
  (the command line turns SIGTERM into an exception).

Output folders that a command only means to write into are created on the
first write (`plan_folder`), and removed again if a failure leaves them empty
(`remove_empty_planned`), so bad input never leaves an empty folder behind.

The files of one result (a report's tables, figures and page) are written
`together`: each is made aside as above, and they are renamed into place only
when the last is made, so a failure half-way writes none of them.
"""

from __future__ import annotations

import errno
import os
import shutil
import stat
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator

from .errors import OutputError

STDOUT = "-"

_planned: dict[Path, bool] = {}  # folder -> whether we created it
_held: list[list[tuple[str, Path]]] = []  # the open `together` blocks' (temporary, target) pairs


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def is_special(path: "str | Path") -> bool:
    """``-``, or an existing FIFO, character or block device (after symlinks)."""
    if str(path) == STDOUT:
        return True
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return stat.S_ISFIFO(mode) or stat.S_ISCHR(mode) or stat.S_ISBLK(mode)


def resolve(path: "str | Path") -> Path:
    """The file a write of ``path`` changes: a symlink's target (followed to the end)."""
    path = Path(path)
    return Path(os.path.realpath(path)) if path.is_symlink() else path


def plan_folder(folder: "str | Path") -> Path:
    """Marks ``folder`` as an output folder to create on the first write into it."""
    folder = Path(folder)
    _planned.setdefault(folder, False)
    return folder


def _ensure_folder(folder: Path) -> None:
    for planned in list(_planned):
        if (folder == planned or planned in folder.parents) and not planned.is_dir():
            try:
                planned.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise OutputError(f"output '{planned}': cannot create the folder ({exc.strerror})") from None
            _planned[planned] = True


def remove_empty_planned() -> None:
    """Removes the planned folders this process created that are still empty."""
    for folder, created in list(_planned.items()):
        if created:
            try:
                folder.rmdir()  # only if empty
            except OSError:
                pass
    _planned.clear()


def _failed(path, exc: OSError) -> OutputError:
    reason = exc.strerror or str(exc)
    if exc.errno == errno.ENOSPC:
        reason = "no space left on the device"
    return OutputError(f"output '{path}': cannot write ({reason})")


def write_atomic(path: "str | Path", write: Callable[[str], None]) -> Path:
    """Calls ``write(temporary_path)``, then puts the result at ``path`` (see the module's notes)."""
    shown = path
    if is_special(path):
        _write_through(path, write)
        return Path(path)
    path = resolve(path)
    folder = path.parent if str(path.parent) else Path(".")
    _ensure_folder(folder)
    try:
        old = os.stat(path)
    except OSError:
        old = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=folder)
    except OSError as exc:
        raise _failed(shown, exc) from None
    os.close(fd)
    try:
        try:
            write(tmp)
            if old is not None and stat.S_ISREG(old.st_mode):
                os.chmod(tmp, stat.S_IMODE(old.st_mode))
                if os.geteuid() == 0:
                    try:
                        os.chown(tmp, old.st_uid, old.st_gid)
                    except OSError:
                        pass
            else:
                os.chmod(tmp, 0o666 & ~_umask())
            if _held:
                _held[-1].append((tmp, path))
            else:
                os.replace(tmp, path)
        except OSError as exc:
            raise _failed(shown, exc) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


@contextmanager
def together() -> Iterator[None]:
    """Every `write_atomic` in the block lands when the block ends, or none does: on an
    exception the files made so far are dropped. A block inside another lands with the outer."""
    held: list[tuple[str, Path]] = []
    _held.append(held)
    try:
        yield
    except BaseException:
        _drop(held)
        raise
    finally:
        _held.pop()  # blocks nest, so this one is the last
    if _held:
        _held[-1].extend(held)
        return
    for k, (tmp, path) in enumerate(held):
        try:
            os.replace(tmp, path)
        except OSError as exc:
            _drop(held[k:])
            raise _failed(path, exc) from None


def staged(path: "str | Path") -> Path:
    """Where ``path``'s newest content is to be read: its temporary while a `together`
    block still holds it back, else ``path`` itself."""
    target = resolve(path)
    for held in reversed(_held):
        for tmp, p in reversed(held):
            if p == target:
                return Path(tmp)
    return Path(path)


def _drop(held: list[tuple[str, Path]]) -> None:
    for tmp, _ in held:
        Path(tmp).unlink(missing_ok=True)


def _write_through(path: "str | Path", write: Callable[[str], None]) -> None:
    """Makes the content aside (in the system's temporary folder), then copies it to ``path``."""
    fd, tmp = tempfile.mkstemp(prefix=".hydrogas.")
    os.close(fd)
    try:
        write(tmp)
        try:
            with open(tmp, "rb") as src:
                if str(path) == STDOUT:
                    sys.stdout.flush()
                    shutil.copyfileobj(src, sys.stdout.buffer)
                    sys.stdout.buffer.flush()
                else:
                    with open(path, "wb") as dst:
                        shutil.copyfileobj(src, dst)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise _failed(path, exc) from None
    finally:
        Path(tmp).unlink(missing_ok=True)


#: What a spreadsheet reads as the start of a formula in a cell.
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def csv_safe(df):
    """``df`` with every text cell that a spreadsheet would run as a formula
    (starting ``= + - @``, a tab or a carriage return: a rig file named
    ``=HYPERLINK(...)``) prefixed with ``'``, which shows it as text. Numbers are
    untouched; ``df`` itself is never changed (a copy is made if a cell is)."""
    out = None
    for column in df.columns:
        values = df[column]
        if values.dtype != object and str(values.dtype) not in ("string", "str"):
            continue
        risky = values.map(lambda v: isinstance(v, str) and v.startswith(FORMULA_STARTS)).astype(bool)
        if risky.any():
            out = df.copy() if out is None else out
            out[column] = out[column].astype(object)
            out.loc[risky, column] = "'" + values[risky].astype(str)
    return df if out is None else out


def write_text_atomic(path: "str | Path", text: str) -> Path:
    return write_atomic(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


def check_writable_file(path: "str | Path", what: str = "output") -> Path:
    """Fails (`OutputError`) before any work when ``path`` cannot be written:
    a folder, a missing or unwritable folder (found by creating a file there,
    as ``os.access`` says yes to root everywhere, even in ``/proc``)."""
    if is_special(path):
        if str(path) != STDOUT and not os.access(path, os.W_OK):
            raise OutputError(f"{what} '{path}': not writable")
        return Path(path)
    target = resolve(path)
    if target.is_dir():
        raise OutputError(f"{what} '{path}': is a folder, not a file")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        if any(folder == p or p in folder.parents for p in _planned):
            return Path(path)  # inside an output folder still to be made
        raise OutputError(f"{what} '{path}': the folder '{folder}' does not exist")
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=".probe", dir=folder)
    except OSError as exc:
        raise OutputError(f"{what} '{path}': cannot create a file in '{folder}' ({exc.strerror})") from None
    os.close(fd)
    os.unlink(probe)
    return Path(path)


def check_writable_folder(path: "str | Path", what: str = "output") -> Path:
    """Fails before any work when ``path`` cannot be an output folder; does not
    create it (the first write does, `plan_folder`)."""
    if not str(path).strip():
        raise OutputError(f"{what}: empty; name a folder (. for this one)")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"{what} '{path}': exists and is not a folder")
    existing = p
    while not existing.is_dir():
        if existing.exists() or existing == existing.parent:
            raise OutputError(f"{what} '{path}': cannot create the folder")
        existing = existing.parent if str(existing.parent) else Path(".")
        if existing == Path("."):
            break
    try:
        fd, probe = tempfile.mkstemp(prefix=".hydrogas.", suffix=".probe", dir=existing)
    except OSError as exc:
        where = "folder" if existing == p else f"folder '{existing}' it would be made in"
        raise OutputError(f"{what} '{path}': cannot write in the {where} ({exc.strerror})") from None
    os.close(fd)
    os.unlink(probe)
    return plan_folder(p)
