"""Files written so that a reader never sees half of one: atomic replace, write-if-changed, JSON with volatile
keys, and a folder lock for a read-update-replace that two processes may run at once."""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np


def jsonable(x: Any) -> Any:
    """Convert numpy scalars/arrays and tuples into plain JSON types; NaN/inf become None."""
    if isinstance(x, Mapping):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: Permissions of a written file: 0644 under the usual umask (what ``open`` gives, not mkstemp's 0600); read once.
FILE_MODE = 0o666 & ~_umask()


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename (mode 0644)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@contextlib.contextmanager
def folder_lock(folder: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``folder`` (POSIX ``flock`` on the folder itself, so no lock file is left) while a
    read-update-replace of a file in it runs: two chapters that run at once (two terminals, the parallel tests)
    do not lose each other's entries of a file they share, such as the figures manifest."""
    import fcntl

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)      # closing the descriptor releases the lock


def write_if_changed(path: Path, data: bytes) -> bool:
    """:func:`atomic_write_bytes` unless ``path`` already holds exactly ``data``; True when it wrote."""
    path = Path(path)
    if path.exists() and path.read_bytes() == data:
        return False
    atomic_write_bytes(path, data)
    return True


def _without(doc: Any, volatile: tuple[str, ...]) -> Any:
    return {k: v for k, v in doc.items() if k not in volatile} if isinstance(doc, dict) else doc


def _dirty(doc: Any) -> bool:
    """Whether a document's provenance says it was written from a tree with uncommitted code changes."""
    return bool(isinstance(doc, dict) and doc.get("provenance", {}).get("git", {}).get("dirty"))


def write_json(path: Path, obj: Any, volatile: tuple[str, ...] = ()) -> bool:
    """Atomically write ``obj`` as indented JSON (keys in insertion order, which the code fixes); True when it wrote.

    ``volatile``: top-level keys (such as ``provenance``) that say when and where the content was made, not what
    it is. When the file already holds the same content outside them, it is left as it is, byte for byte.
    """
    doc = jsonable(obj)
    if volatile and Path(path).exists():
        try:
            old = json.loads(Path(path).read_text())
        except (OSError, ValueError):
            old = None
        same = old is not None and json.dumps(_without(old, volatile)) == json.dumps(_without(doc, volatile))
        if same and not (_dirty(old) and not _dirty(doc)):   # a clean rerun still replaces a dirty tree's stamp
            return False     # the same content in the same order
    return write_if_changed(Path(path), (json.dumps(doc, indent=1) + "\n").encode())


def read_json(path: Path) -> Any:
    """Read a JSON file; FileNotFoundError names the path."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no results file at {path}")
    return json.loads(path.read_text())
