"""The output directory of a run: checked before any work, and held by one run at a time.

The lock is an advisory ``flock`` on ``DIR/.pcslab.lock``: the kernel releases it when its
process ends, however it ends (``kill -9`` included), so there is never a stale lock to clear. The
file says who holds it, for the message a second run gets.
"""

from __future__ import annotations

import json
import os
import socket
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from pcslab.errors import InputError

LOCK_NAME = ".pcslab.lock"
#: the command whose results a directory holds
OWNER_NAME = ".pcslab-command"
#: marks a directory this run created (removed again if the run is refused)
CREATED_NAME = ".pcslab-new"


def prepare_out(out: str | Path) -> Path:
    """``out`` created and shown writable, or an :class:`InputError` saying why not.

    A directory it creates is marked, so that :func:`remove_if_unused` can take it away again
    when the run is refused before writing anything."""
    text = str(out)
    if not text.strip():
        raise InputError("--out is empty; give the directory to write results into")
    path = Path(text)
    try:
        if path.is_symlink() and not path.exists():
            raise InputError(f"--out {text!r} is a link to {os.readlink(path)!r}, which does not exist")
        if path.exists() and not path.is_dir():
            raise InputError(f"--out {text!r} is a file, not a directory")
        created = not path.exists()
        if not created:
            _refuse_the_users_files(path)
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".pcslab-write-test-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
        if created:
            (path / CREATED_NAME).write_bytes(b"")
    except OSError as e:
        raise InputError(f"--out {text!r} is not writable: {e.strerror or e}") from None
    return path


def _refuse_the_users_files(path: Path) -> None:
    """A directory pcslab has not written holds the user's files, and a run would overwrite those
    of the names it writes (summary.json, report.html, ...): refused, before anything is written.
    A hidden file only pcslab writes makes it a pcslab run's, even one written before the owner
    mark existed, or by a study's Python function (a culture's checkpoint)."""
    from pcslab.studies.culture.checkpoint import CHECKPOINT_NAME

    names = [p.name for p in path.iterdir()]
    if any(name in (OWNER_NAME, LOCK_NAME, CHECKPOINT_NAME) for name in names):
        return
    theirs = sorted(name for name in names if not name.startswith("."))
    if theirs:
        more = f" and {len(theirs) - 1} more" if len(theirs) > 1 else ""
        raise InputError(
            f"--out {str(path)!r} holds files pcslab did not write ({theirs[0]!r}{more}); choose an empty or "
            "new directory, so that none of them is overwritten"
        )


def remove_if_unused(out: Path) -> None:
    """Remove ``out`` if this run created it and wrote nothing into it (it was refused)."""
    out = Path(out)
    names = {p.name for p in out.iterdir()} if out.is_dir() else set()
    if CREATED_NAME in names and names <= {CREATED_NAME, LOCK_NAME, OWNER_NAME}:
        for name in names:
            (out / name).unlink(missing_ok=True)
        out.rmdir()


def claim(out: Path, command: str) -> None:
    """Mark ``out`` as ``command``'s, or refuse if another command's results are in it."""
    owner = Path(out) / OWNER_NAME
    try:
        previous = owner.read_text().strip()
    except OSError:
        previous = ""
    if previous and previous != command:
        raise InputError(f"{str(out)!r} holds the results of {previous}; choose another --out for {command}")
    if not previous:
        owner.write_text(command + "\n")


def _holder(lock_path: Path) -> str:
    try:
        info = json.loads(lock_path.read_text() or "{}")
    except (OSError, ValueError):
        return "another pcslab run"
    started = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(info.get("started", 0)))
    return f"pid {info.get('pid')} on {info.get('host')} ({info.get('command')}, started {started})"


@contextmanager
def hold(out: Path, command: str):
    """Hold ``out`` for this process, or raise :class:`InputError` naming the holder."""
    try:
        import fcntl
    except ImportError:  # not POSIX: no lock, as before
        yield
        return
    lock_path = Path(out) / LOCK_NAME
    fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError(
                f"{str(out)!r} is in use by {_holder(lock_path)}; wait for it to finish, or choose another --out"
            ) from None
        info = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "command": command,
            "started": time.time(),
            "argv": sys.argv,
        }
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps(info).encode())
        claim(out, command)
        yield
        (Path(out) / CREATED_NAME).unlink(missing_ok=True)  # the run went through: the directory stays
    finally:
        os.close(fd)  # releases the lock
