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
import os
import re
import time
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import ClassVar
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from priorlib.paths import results_dir
from priorlib.profiles import PROFILE_NAMES, RunSettings
from priorlib.report.files import atomic_write_bytes, jsonable, read_json, write_json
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
    ``condition_fields``, and its ``seed`` field if it has one.

    A unit whose run reads the chapter's profile has a ``settings`` field: given the profile, it keeps only the
    fields named in ``reads`` (a :class:`~priorlib.profiles.RunSettings`), so the spec says what its run depends on
    and a run that reads another field fails at once, naming it."""

    condition_fields: ClassVar[tuple[str, ...]] = ()
    reads: ClassVar[tuple[str, ...]] = ()
    """The profile fields the unit's run reads (those its ``settings`` keep)."""

    def __post_init__(self) -> None:
        if not hasattr(self, "settings"):
            return
        given = self.settings  # type: ignore[attr-defined]
        if isinstance(given, RunSettings):
            if given.fields != tuple(sorted(set(self.reads))):
                raise ValueError(f"{type(self).__name__} reads {sorted(set(self.reads))}; its settings hold "
                                 f"{list(given.fields)}")
            return
        object.__setattr__(self, "settings", RunSettings(given, self.reads))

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


def _key(key: UnitKey | str) -> str:
    return str(key)


def unit_items(units: Mapping[Any, Any] | Iterable[Any]) -> list[tuple[str, Any]]:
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
        self.parameters = jsonable(dict(parameters))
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
        self.units[key] = jsonable(dict(metrics))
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
        self.summary = jsonable(dict(summary))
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

    def unfinished(self, record: ExperimentRecord, items: list[tuple[str, Any]]) -> dict[str, Any]:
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
        items = unit_items(units)
        todo = self.unfinished(record, items)
        with units_bar(progress, len(items), record) as bar:
            bar.update(len(items) - len(todo))
            for key, spec in todo.items():
                t0 = time.perf_counter()
                metrics, curves = fn(spec)
                record.add(key, metrics, curves, time.perf_counter() - t0)
                bar.update(1)

class _NoBar:
    def update(self, n: int = 1) -> None:
        pass


@contextlib.contextmanager
def units_bar(progress: Any, total: int, record: ExperimentRecord) -> Iterator[Any]:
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
