"""Users' files in, result files out: the safe edges of every command.

Reading (:func:`read_text`): a user's input file (vehicle, scenario, sweep, hardpoint TOML,
.tir, CSV tables) must be a regular file (not a folder, device, FIFO or socket: ``/dev/zero``
is refused without reading a byte), at most :data:`MAX_INPUT_BYTES` long (only that many bytes
plus one are ever read), and text: a NUL byte means a binary file, and bytes that are not
UTF-8 are refused with their line and column (or read as Latin-1 where a format allows it,
such as .tir files written on old Windows tools). Errors are :class:`InputError` and name the
file and what is wrong with it, never its content.

Writing:

* :func:`atomic_write` writes a file beside its destination, fsyncs it, renames it into place
  and fsyncs the folder, so a reader sees the old file or the whole new one, also after a
  power cut; the file's mode follows the umask (0666 & ~umask), as ``open()`` would give.
* :func:`check_output_dir` tells before any work starts whether an ``--out`` folder can be
  written: not a file, not under a file, writable (tried, not guessed from mode bits).
* :func:`output_folder` builds a result folder under a temporary name and moves it into place
  only when complete; on any error nothing is left behind.

Every message names a token (a path, an option, a key), never text read from a file.
"""
from __future__ import annotations

import contextlib
import copy
import math
import os
import shutil
import stat
import tempfile
import threading
import tomllib
from pathlib import Path

#: The largest input file read [bytes]. A vehicle file is ~5 kB, a .tir ~20 kB, a measured
#: steer table at 1 kHz for ten minutes ~10 MB.
MAX_INPUT_BYTES = 32 * 1024 * 1024


class InputError(ValueError):
    """A bad input (file, value or option); the message is one line naming the file, the line
    or key or option, the value and what would be valid. The CLI prints it and exits 2."""


class OutputError(InputError):
    """An output path that cannot be written (a file, under a file, read-only)."""


def token(value, limit: int = 40) -> str:
    """``repr(value)`` shortened to ``limit`` characters: the offending token in a message."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return text[:limit - 3] + "..."


def finite_number(val, what: str, error=InputError, unit: str = "") -> float:
    """``val`` as a float if it is a finite number (not a bool); ``error("<what> = <token>
    must be a number")`` (or "must be finite") otherwise. ``what`` names the key, with its
    location."""
    tail = f" ({unit})" if unit else ""
    if isinstance(val, bool) or not isinstance(val, (int, float)):
        raise error(f"{what} = {token(val)} must be a number{tail}")
    val = float(val)
    if not math.isfinite(val):
        raise error(f"{what} = {val} must be finite{tail}")
    return val


# ------------------------------------------------------------------------------- reading --
def read_bytes(path, what: str = "input file", max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of a regular file of at most ``max_bytes``; :class:`InputError` otherwise."""
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{path}: cannot read {what} (no such file)") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read {what} ({exc.strerror})") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{path}: is a folder, not a {what}")
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{path}: is not a regular file (a device, FIFO or socket); give a "
                         f"{what}")
    if st.st_size > max_bytes:
        raise InputError(f"{path}: {what} of {st.st_size} bytes exceeds the "
                         f"{max_bytes // (1024 * 1024)} MiB input cap")
    try:
        with open(path, "rb") as f:
            data = f.read(max_bytes + 1)
    except OSError as exc:
        raise InputError(f"{path}: cannot read {what} ({exc.strerror})") from None
    if len(data) > max_bytes:  # a file that grew, or a /proc file of size 0
        raise InputError(f"{path}: {what} exceeds the {max_bytes // (1024 * 1024)} MiB "
                         "input cap")
    return data


def decode_text(data: bytes, path, what: str = "input file",
                fallback: str | None = None) -> str:
    """UTF-8 text of ``data`` (a BOM is dropped); NUL bytes mean binary. ``fallback`` (e.g.
    ``"latin-1"``) decodes what is not UTF-8 instead of refusing it."""
    if b"\x00" in data:
        raise InputError(f"{path}: is a binary file, not a text {what}")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        if fallback:
            return data.decode(fallback)
        line = data.count(b"\n", 0, exc.start) + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise InputError(f"{path}:{line}: not UTF-8 text (an invalid byte at column {col}); "
                         f"save the {what} as UTF-8") from None


def read_text(path, what: str = "input file", fallback: str | None = None,
              max_bytes: int = MAX_INPUT_BYTES) -> str:
    """A user's text file, checked as the module docstring says."""
    return decode_text(read_bytes(path, what, max_bytes), path, what, fallback)


def read_toml(path, what: str = "TOML file", error=InputError) -> tuple[dict, str]:
    """(parsed table, text) of a TOML file; a syntax error is ``error`` with file and line
    (tomllib's message gives the line and column, not the text). Parsed files are cached
    per (path, modification time, size); the caller gets its own copy."""
    try:
        st = os.stat(path)
        key = (str(Path(path).absolute()), st.st_mtime_ns, st.st_size, st.st_ino)
    except OSError:
        key = None
    if key is not None and key in _toml_cache:
        raw, text = _toml_cache[key]
        return copy.deepcopy(raw), text
    try:
        text = read_text(path, what)
    except InputError as exc:
        raise error(str(exc)) from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from None
    if key is not None and stat.S_ISREG(st.st_mode):
        if len(_toml_cache) > 256:
            _toml_cache.clear()
        _toml_cache[key] = (copy.deepcopy(raw), text)
    return raw, text


_toml_cache: dict = {}


# ------------------------------------------------------------------------------- writing --
_umask_lock = threading.Lock()


def umask() -> int:
    """The process umask (read from /proc where it can be, without changing it)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    with _umask_lock:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def fsync_dir(path) -> None:
    """Make a rename in folder ``path`` durable (where the platform allows it)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write(path, write, binary: bool = False) -> None:
    """Write ``path`` with ``write(f)`` atomically and durably (see the module docstring)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~umask())
        with os.fdopen(fd, "wb" if binary else "w", **({} if binary else
                                                         {"encoding": "utf-8"})) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    fsync_dir(path.parent)


def _existing_ancestor(path: Path) -> Path:
    p = path.absolute()
    while not os.path.lexists(p) and p != p.parent:
        p = p.parent
    return p


def check_output_dir(out, option: str = "--out") -> Path:
    """``out`` as a Path if a folder can be written there (it exists as a writable folder, or
    can be created); :class:`OutputError` naming ``option`` otherwise. Creates nothing."""
    out = Path(out)
    name = f"{option} {out}" if option else str(out)
    if str(out) == "":
        raise OutputError(f"{option or 'output folder'}: an empty path; give a folder")
    if os.path.lexists(out) and not out.is_dir():
        raise OutputError(f"{name}: is a file, not a folder")
    base = out if out.is_dir() else _existing_ancestor(out)
    if not base.is_dir():
        raise OutputError(f"{name}: {base} is a file, so no folder can be made under it")
    try:
        fd, probe = tempfile.mkstemp(dir=base, prefix=".write-test.")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(f"{name}: cannot write in {base} ({exc.strerror}); give a "
                          "writable folder") from None
    return out


@contextlib.contextmanager
def output_folder(out, option: str = "--out", markers: tuple[str, ...] = ()):
    """Yield a temporary folder to fill; on success its files appear in ``out`` (created
    with its parents), on an exception nothing is left behind.

    ``out`` missing: the whole folder is renamed into place (atomic). ``out`` an existing
    folder: the new files replace theirs one by one (each atomically; other files stay), the
    names in ``markers`` last (e.g. ``summary.json``, the mark of a complete run)."""
    out = check_output_dir(out, option)
    exists = out.is_dir()
    base = out if exists else _existing_ancestor(out)
    tmp = Path(tempfile.mkdtemp(dir=base, prefix=f".{out.name or 'out'}.", suffix=".partial"))
    try:
        os.chmod(tmp, 0o777 & ~umask())
        yield tmp
        if exists:
            for name in sorted(os.listdir(tmp), key=lambda n: (n in markers, n)):
                target = out / name
                if target.is_dir() and not target.is_symlink():
                    shutil.rmtree(target)
                os.replace(tmp / name, target)
            fsync_dir(out)
            os.rmdir(tmp)
        else:
            out.parent.mkdir(parents=True, exist_ok=True)
            os.rename(tmp, out)
            fsync_dir(out.parent)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
