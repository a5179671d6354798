"""The results store: one JSON (+ .npz curves) per experiment, written atomically, unit by unit.

``data/results/<chapter>/<profile>/<experiment>.json`` holds the metrics of every finished unit
(a :class:`UnitKey`: a condition and a seed, written as ``"<condition>/seed<n>"``), an optional summary, and a
``provenance`` record (git commit of the write and of each unit's computation, package versions,
parameters, seeds, wall times). Arrays
(learning curves) live beside it in ``<experiment>.npz``. Both are replaced atomically after each
unit, so an interrupted run loses nothing already finished, and a rerun skips finished units
unless told to redo them. Everything outside ``provenance`` depends only on parameters and seeds.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import tempfile
import time
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import ClassVar
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from priorlib.paths import results_dir
from priorlib.profiles import PROFILE_NAMES
from priorlib.report.provenance import provenance

#: Environment variable of figures-only runs: a unit missing from the store is an error, never computed.
FIGURES_ONLY_ENV = "PRIORLIB_FIGURES_ONLY"


@dataclass(frozen=True, order=True)
class UnitKey:
    """One unit of an experiment: a condition (method, reward, map…; ``""`` for none) and a seed (None for none).

    Its string form is the key in the results JSON: ``"<condition>/seed<n>"``, ``"seed<n>"`` or ``"<condition>"``.
    Code keeps the typed key; the string is never parsed back.
    """

    condition: str = ""
    seed: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.condition, str):
            raise TypeError(f"condition must be a string, got {self.condition!r}")
        if self.seed is not None and (not isinstance(self.seed, int) or isinstance(self.seed, bool)):
            raise TypeError(f"seed must be an integer or None, got {self.seed!r}")
        if self.seed is None and not self.condition:
            raise ValueError("a unit needs a condition, a seed or both")
        if re.fullmatch(r"(.*/)?seed\d+", self.condition):
            raise ValueError(f"condition {self.condition!r} ends like a seed; its key would collide with a seeded unit's")

    def __str__(self) -> str:
        if self.seed is None:
            return self.condition
        return f"{self.condition}/seed{self.seed}" if self.condition else f"seed{self.seed}"


@dataclass(frozen=True)
class Unit:
    """Base of a unit spec (a small frozen dataclass): its ``key`` is the condition made of the fields named in
    ``condition_fields``, and its ``seed`` field if it has one."""

    condition_fields: ClassVar[tuple[str, ...]] = ()

    @property
    def key(self) -> UnitKey:
        parts = tuple(str(getattr(self, f)) for f in self.condition_fields)
        return UnitKey(condition(*parts) if parts else "", getattr(self, "seed", None))


def condition(*parts: str) -> str:
    """A condition name from its parts (``condition("q_learning", "dense") == "q_learning/dense"``)."""
    bad = [p for p in parts if not isinstance(p, str) or not p or "/" in p]
    if bad:
        raise ValueError(f"condition parts must be non-empty strings without '/', got {bad}")
    return "/".join(parts)


def default_workers() -> int:
    """Worker processes for a chapter's units: ``PRIORLIB_WORKERS`` if set, else the CPUs this process may use."""
    env = os.environ.get("PRIORLIB_WORKERS")
    if env is not None:
        if not env.isdigit() or int(env) < 1:
            raise ValueError(f"PRIORLIB_WORKERS must be an integer >= 1, got {env!r}")
        return int(env)
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _key(key: UnitKey | str) -> str:
    return str(key)


def _unit_items(units: Mapping[Any, Any] | Iterable[Any]) -> list[tuple[str, Any]]:
    """(key string, spec) pairs from a mapping key → spec, or from specs that carry their own ``key``."""
    if isinstance(units, Mapping):
        return [(_key(k), v) for k, v in units.items()]
    items = []
    for spec in units:
        if not hasattr(spec, "key"):
            raise TypeError(f"a unit spec needs a 'key' attribute (a UnitKey), got {spec!r}")
        items.append((_key(spec.key), spec))
    keys = [k for k, _ in items]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise ValueError(f"duplicate unit keys: {dup}")
    return items


def _jsonable(x: Any) -> Any:
    """Convert numpy scalars/arrays and tuples into plain JSON types; NaN/inf become None."""
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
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
    doc = _jsonable(obj)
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


class ExperimentRecord:
    """One experiment's results file: finished units, their curves, a summary and provenance."""

    def __init__(self, path: Path, name: str, chapter: str, profile: str, parameters: Mapping[str, Any],
                 seeds: list[int], redo: bool = False, unpublished: tuple[str, ...] = ()):
        self.path, self.npz_path = path, path.with_suffix(".npz")
        #: Curves whose names start with one of these prefixes (large arrays such as model parameters, needed by a
        #: later experiment of the same run, not by its figures) go to ``<name>.unpublished.npz`` (not committed).
        self.unpublished = tuple(unpublished)
        self.unpublished_path = path.with_suffix(".unpublished.npz")
        self._hidden: dict[str, np.ndarray] = {}
        self.name, self.chapter, self.profile = name, chapter, profile
        self.parameters = _jsonable(dict(parameters))
        self.seeds = [int(s) for s in seeds]
        self.units: dict[str, dict[str, Any]] = {}
        self.unit_wall_s: dict[str, float] = {}
        self.unit_commit: dict[str, str] = {}
        self.summary: dict[str, Any] | None = None
        self._curves: dict[str, np.ndarray] = {}
        self.discarded_stale = False
        self._provenance = provenance()  # git and package look-ups once per run, not once per unit
        if path.exists() and not redo:
            self._load()

    def _load(self) -> None:
        old = read_json(self.path)
        if old.get("provenance", {}).get("parameters") != self.parameters:
            self.discarded_stale = True  # other parameters: the old units are not results of this run
            return
        self.units = old.get("units", {})
        self.summary = old.get("summary")
        self.unit_wall_s = old["provenance"].get("unit_wall_time_s", {})
        self.unit_commit = old["provenance"].get("unit_commit", {})
        if self.npz_path.exists():
            with np.load(self.npz_path) as z:
                self._curves = {k: z[k] for k in z.files}
        if self.unpublished and self.unpublished_path.exists():
            with np.load(self.unpublished_path) as z:
                self._hidden = {k: z[k] for k in z.files}

    def done(self, key: UnitKey | str) -> bool:
        """True when unit ``key`` has already finished."""
        return _key(key) in self.units

    def attach(self, key: UnitKey | str, curves: Mapping[str, np.ndarray]) -> None:
        """Add ``curves`` to a finished unit, its metrics untouched (for example a model's parameters computed again
        where the published results lack them); writes the files at once."""
        k = _key(key)
        if k not in self.units:
            raise KeyError(f"unit {k!r} has not run in {self.path}")
        self._write_curves(k, curves)

    def _write_curves(self, key: str, curves: Mapping[str, np.ndarray]) -> None:
        hidden = {c for c in curves if self.unpublished and c.startswith(self.unpublished)}
        for cname, arr in curves.items():
            (self._hidden if cname in hidden else self._curves)[f"{key}::{cname}"] = np.asarray(arr)
        if hidden:
            buf = io.BytesIO()
            np.savez(buf, **self._hidden)
            atomic_write_bytes(self.unpublished_path, buf.getvalue())
        if len(hidden) < len(curves):
            buf = io.BytesIO()
            np.savez_compressed(buf, **self._curves)
            atomic_write_bytes(self.npz_path, buf.getvalue())

    def add(self, key: UnitKey | str, metrics: Mapping[str, Any], curves: Mapping[str, np.ndarray] | None = None,
            wall_time_s: float = 0.0) -> None:
        """Record a finished unit and write the files at once (curves first, then the JSON)."""
        key = _key(key)
        if curves:
            self._write_curves(key, curves)
        self.units[key] = _jsonable(dict(metrics))
        self.unit_wall_s[key] = round(float(wall_time_s), 4)
        self.unit_commit[key] = str(self._provenance["git"]["commit"])
        self._write()

    def metrics(self, key: UnitKey | str) -> dict[str, Any]:
        """Metrics of a finished unit; KeyError names a missing unit."""
        key = _key(key)
        if key not in self.units:
            raise KeyError(f"unit {key!r} has not run in {self.path}")
        return self.units[key]

    def curve(self, key: UnitKey | str, name: str) -> np.ndarray:
        """One stored curve of a unit."""
        full = f"{_key(key)}::{name}"
        if full in self._hidden:
            return self._hidden[full]
        if full not in self._curves:
            where = self.unpublished_path if self.unpublished and name.startswith(self.unpublished) else self.npz_path
            raise KeyError(f"no curve {name!r} for unit {_key(key)!r} in {where}")
        return self._curves[full]

    def curve_names(self, key: UnitKey | str) -> list[str]:
        """The names of a unit's stored curves (KeyError names a missing unit)."""
        k = _key(key)
        if k not in self.units:
            raise KeyError(f"unit {k!r} has not run in {self.path}")
        return [full.split("::", 1)[1] for full in (*self._curves, *self._hidden) if full.split("::", 1)[0] == k]

    def per_seed(self, condition: str, metric: str, seeds: Iterable[int] | None = None) -> list[Any]:
        """``metric`` of ``condition``'s unit for each seed (the record's seeds unless given), in seed order."""
        return [self.metrics(UnitKey(condition, s))[metric] for s in (self.seeds if seeds is None else seeds)]

    def mean_over_seeds(self, condition: str, metric: str, seeds: Iterable[int] | None = None) -> float:
        """Mean of ``metric`` over the seeds of ``condition`` (None values raise, naming the unit)."""
        vals = self.per_seed(condition, metric, seeds)
        if any(v is None for v in vals):
            raise ValueError(f"{metric} of {condition!r} is None on some seed: {vals}")
        return float(np.mean(vals))

    def curves(self, condition: str, name: str, seeds: Iterable[int] | None = None) -> list[np.ndarray]:
        """One stored curve of ``condition`` for each seed, in seed order."""
        return [self.curve(UnitKey(condition, s), name) for s in (self.seeds if seeds is None else seeds)]

    def reorder(self, keys: list[str]) -> None:
        """Put the units in the order of ``keys`` (others after, as they were) and write if that changed the file."""
        rank = {k: i for i, k in enumerate(keys)}
        order = sorted(self.units, key=lambda k: rank.get(k, len(rank)))
        if order != list(self.units):
            self.units = {k: self.units[k] for k in order}
            self.unit_wall_s = {k: self.unit_wall_s[k] for k in order if k in self.unit_wall_s}
            self.unit_commit = {k: self.unit_commit[k] for k in order if k in self.unit_commit}
            self._write()

    def finish(self, summary: Mapping[str, Any]) -> None:
        """Store the experiment's summary (aggregates over units) and write."""
        self.summary = _jsonable(dict(summary))
        self._write()

    def _write(self) -> None:
        prov = dict(self._provenance, written_at=datetime.now(timezone.utc).isoformat(timespec="seconds"))
        prov.update(parameters=self.parameters, seeds=self.seeds, unit_wall_time_s=self.unit_wall_s,
                    unit_commit=self.unit_commit, wall_time_s=round(sum(self.unit_wall_s.values()), 4))
        write_json(self.path, {
            "experiment": self.name, "chapter": self.chapter, "profile": self.profile,
            "units": self.units, "summary": self.summary, "provenance": prov,
        }, volatile=("provenance",))


class ResultStore:
    """The results of one chapter at one profile, under ``data/results/<chapter>/<profile>/``."""

    def __init__(self, chapter: str, profile: str, root: Path | None = None, redo: bool = False):
        if profile not in PROFILE_NAMES:
            raise ValueError(f"unknown profile {profile!r}; allowed: {', '.join(PROFILE_NAMES)}")
        self.chapter, self.profile, self.redo = chapter, profile, redo
        self.dir = Path(root) / chapter / profile if root is not None else results_dir(chapter, profile)

    def experiment(self, name: str, parameters: Mapping[str, Any], seeds: list[int],
                   unpublished: tuple[str, ...] = ()) -> ExperimentRecord:
        """Open (or start) an experiment's record; finished units with the same parameters are kept.
        ``unpublished``: curve-name prefixes kept in ``<name>.unpublished.npz`` (see :class:`ExperimentRecord`)."""
        if not name or "/" in name:
            raise ValueError(f"experiment name must be a plain file stem, got {name!r}")
        return ExperimentRecord(self.dir / f"{name}.json", name, self.chapter, self.profile, parameters, seeds,
                                redo=self.redo, unpublished=unpublished)

    def path(self, name: str) -> Path:
        """The results file of experiment ``name``."""
        return self.dir / f"{name}.json"

    def write_claims(self, claims: list[Any], rules_version: int = 1) -> Path:
        """Write this chapter's and profile's ``claims.json`` (see :func:`priorlib.report.claims.write_claims`)."""
        from priorlib.report.claims import write_claims
        return write_claims(self.chapter, self.profile, claims, self.dir / "claims.json", rules_version)

    def _todo(self, record: ExperimentRecord, items: list[tuple[str, Any]]) -> dict[str, Any]:
        """The unfinished units of ``items``; says how many finished ones are skipped, and refuses to compute
        any in figures-only mode (``PRIORLIB_FIGURES_ONLY=1``, set by ``python -m priorlib figures``)."""
        todo = {k: v for k, v in items if not record.done(k)}
        skipped = len(items) - len(todo)
        if skipped and not getattr(record, "_announced", False):
            record._announced = True
            print(f"{record.chapter}/{record.name}: resuming: {skipped} of {len(items)} unit(s) already finished, "
                  f"skipped (redo=True reruns them)", flush=True)
        if todo and os.environ.get(FIGURES_ONLY_ENV) == "1":
            raise RuntimeError(f"figures only: {len(todo)} unit(s) of {record.chapter}/{record.name} are not in "
                               f"{self.dir} (first: {next(iter(todo))}); recompute them with `python -m priorlib run "
                               f"{record.chapter}` or `make reproduce`")
        return todo

    def run_units(self, record: ExperimentRecord, units: Mapping[Any, Any] | Iterable[Any], fn: Any,
                  progress: Any = True) -> None:
        """Run ``fn(spec) -> (metrics, curves)`` for each unfinished unit in this process, recording each as it ends.

        ``units``: specs that carry their ``key`` (a :class:`UnitKey`), or a mapping key → spec. ``progress``: True
        for a bar over the units (:func:`priorlib.progress.progress_bar`), False for none, or a bar to update.
        """
        items = _unit_items(units)
        todo = self._todo(record, items)
        with _bar(progress, len(items), record) as bar:
            bar.update(len(items) - len(todo))
            for key, spec in todo.items():
                t0 = time.perf_counter()
                metrics, curves = fn(spec)
                record.add(key, metrics, curves, time.perf_counter() - t0)
                bar.update(1)

    def run_units_parallel(self, record: ExperimentRecord, units: Mapping[Any, Any] | Iterable[Any], fn: Any,
                           workers: int | None = None, progress: Any = True, backend: str | None = None) -> None:
        """Like :meth:`run_units`, with ``fn`` (a picklable top-level function) run by an executor
        (:mod:`priorlib.report.executors`): ``backend`` ``"local"`` — ``workers`` processes here (None:
        :func:`default_workers`) — or ``"ray"`` — Ray Core tasks on a cluster; None: ``$PRIORLIB_BACKEND``, else
        local.

        Each unit is recorded as soon as it returns, so an interruption loses only the running ones; at the end
        (also after a failure or Ctrl-C) the file is rewritten with the units in the order given, so it does not
        depend on which worker or node finished first. A failing unit does not stop the others; the first failure
        is raised after them.
        """
        from priorlib.report.executors import make_executor

        items = _unit_items(units)
        workers = default_workers() if workers is None else workers
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        backend = backend or os.environ.get("PRIORLIB_BACKEND") or "local"
        todo = self._todo(record, items)
        if backend == "local" and (workers <= 1 or len(todo) <= 1):
            self.run_units(record, todo, fn, progress)
            record.reorder([k for k, _ in items])     # a resumed file may hold the units in another order
            return
        executor = make_executor(backend, workers=workers)
        failed: BaseException | None = None
        with _bar(progress, len(items), record) as bar:
            bar.update(len(items) - len(todo))
            try:
                for out in executor.run(fn, todo):
                    if out.error is not None:
                        failed = failed or out.error
                        continue
                    metrics, curves = out.result
                    record.add(out.key, metrics, curves, out.wall_s)
                    bar.update(1)
            finally:
                record.reorder([k for k, _ in items])
        if failed is not None:
            raise failed


class _NoBar:
    def update(self, n: int = 1) -> None:
        pass


@contextlib.contextmanager
def _bar(progress: Any, total: int, record: ExperimentRecord) -> Iterator[Any]:
    """The progress bar of a run of units: a new one (True), none (False/None), or the caller's own."""
    if progress is True:
        from priorlib.progress import progress_bar

        bar = progress_bar(total=total, desc=f"{record.chapter}/{record.name}", unit="unit")
        try:
            yield bar
        finally:
            bar.close()
    elif not progress:
        yield _NoBar()
    else:
        yield progress
