"""Verify recomputed results against the published ones: ``data/verify/README.md`` (+ ``verification.json``).

``python -m priorlib reproduce`` recomputes every unit of the published ``default`` results into a fresh folder
beside them (``data/verify/recomputed-<commit>/results/``, never over them); :func:`verify_run_dir` compares each
results file with its published twin, outside ``provenance`` (which says when and where, not what):

* each (experiment, condition, metric) over its seeds is **identical** when every value matches bit for bit
  (the same code on the same numerical path gives this), **rounding** when no value moved by more than
  :data:`ROUNDING_TOL` of its size (another summation order);
* otherwise, for a numeric metric measured on 2 or more seeds, **within CI** when the recomputed mean over the
  seeds lies inside the 95 % Student-t interval of the published seeds' mean (:func:`priorlib.stats.aggregate`):
  the run is a different draw of the same experiment, as on another CPU whose kernels round differently;
* otherwise a **mismatch**, reported with its size (the largest absolute difference, and the means);
* each claim's verdict must be the same: a changed verdict is a mismatch whatever the numbers;
* summaries (aggregates of the units) and curve files that are not bit-identical are **derived_differs**: they
  move with the units, which the rows above judge;
* a unit, file or curve that is present on one side only is **missing**.
"""

from __future__ import annotations

import json
import math
import platform
import re
from collections import defaultdict
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from priorlib.paths import DATA_DIR, PUBLISHED_PROFILE, RESULTS_DIR, repo_path
from priorlib.report.files import read_json, write_if_changed, write_json

VERIFY_DIR = DATA_DIR / "verify"
MATCHES = ("identical", "rounding", "within_ci", "same_verdict", "derived_differs", "mismatch", "missing")
#: ``rounding``: not bit-identical, but no value moved by more than this times its size (at least 1): the last
#: bits of a float, as another kernel's summation order gives them.
ROUNDING_TOL = 1e-9
#: Matches that fail a verification.
FAILING = ("mismatch", "missing")
_SEEDED = re.compile(r"^(?:(?P<condition>.*)/)?seed(?P<seed>\d+)$")


@dataclass
class Row:
    """One compared quantity of a chapter: an (experiment, condition, metric) over its seeds, or a claim."""

    experiment: str
    condition: str
    metric: str
    published: str
    recomputed: str
    match: str
    detail: str = ""


@dataclass
class Verification:
    """Rows per chapter, and the folders compared."""

    run_dir: str
    chapters: dict[str, list[Row]] = field(default_factory=dict)
    failed: dict[str, str] = field(default_factory=dict)        # chapters whose recomputation failed, and why
    recomputed_at: list[str] = field(default_factory=list)      # the commits the recomputed units were made at

    def counts(self) -> dict[str, int]:
        out = dict.fromkeys(MATCHES, 0)
        for rows in self.chapters.values():
            for r in rows:
                out[r.match] += 1
        return out

    @property
    def all_matched(self) -> bool:
        c = self.counts()
        return all(c[m] == 0 for m in FAILING) and not self.failed

    def summary_line(self) -> str:
        c = self.counts()
        return (f"{sum(c.values())} quantities: {c['identical']} identical, {c['rounding']} equal to within float "
                f"rounding (relative {ROUNDING_TOL:g}), {c['within_ci']} within the published "
                f"seeds' 95 % CI, {c['same_verdict']} claims with the same verdict from other numbers, "
                f"{c['derived_differs']} summaries or curve files not bit-identical (judged by their units), {c['mismatch']} mismatched, {c['missing']} missing")


def split_key(key: str) -> tuple[str, int | None]:
    """A unit key string back into (condition, seed). Unambiguous: :class:`~priorlib.report.store.UnitKey` refuses
    conditions that end like a seed. For reports over stored files only; code keeps typed keys."""
    m = _SEEDED.match(key)
    if m is None:
        return key, None
    return m.group("condition") or "", int(m.group("seed"))


def _leaves(x: Any, prefix: str = "") -> dict[str, Any]:
    """Scalars and numeric lists of a nested dict, keyed by dotted path."""
    if isinstance(x, dict):
        out: dict[str, Any] = {}
        for k, v in x.items():
            out.update(_leaves(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: x}


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return f"[{len(v)} values]" if len(v) > 4 else json.dumps(v)
    return json.dumps(v) if not isinstance(v, str) else v


def _numeric(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and v is not None and math.isfinite(v)


def _max_abs_diff(a: Any, b: Any) -> float | None:
    try:
        x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    except (TypeError, ValueError):
        return None
    if x.shape != y.shape:
        return None
    d = np.abs(x - y)
    if not d.size or np.all(np.isnan(d)):       # nothing comparable (None on both sides)
        return 0.0 if d.size == 0 or np.array_equal(np.isnan(x), np.isnan(y)) else None
    return float(np.nanmax(d))


def _magnitude(values: list[Any]) -> float:
    try:
        return float(np.nanmax(np.abs(np.concatenate([np.ravel(np.asarray(v, dtype=float)) for v in values]))))
    except (TypeError, ValueError):
        return 1.0


def _compare_group(experiment: str, condition: str, metric: str, pub: dict[int | None, Any],
                   rec: dict[int | None, Any]) -> Row:
    """Compare one metric of one condition over its seeds (seed None: an unseeded unit)."""
    seeds = sorted(pub, key=lambda s: -1 if s is None else s)
    pv, rv = [pub[s] for s in seeds], [rec.get(s) for s in seeds]
    one = len(seeds) == 1
    p_text = _fmt(pv[0]) if one else f"mean {_fmt(float(np.mean(pv)))} ({len(pv)} seeds)" \
        if all(_numeric(v) for v in pv) else f"{len(pv)} seeds"
    r_text = _fmt(rv[0]) if one else f"mean {_fmt(float(np.mean(rv)))} ({len(rv)} seeds)" \
        if all(_numeric(v) for v in rv) else f"{len(rv)} seeds"
    if set(rec) != set(pub):
        return Row(experiment, condition, metric, p_text, r_text, "missing",
                   f"seeds published {sorted(map(str, pub))}, recomputed {sorted(map(str, rec))}")
    if pv == rv:
        return Row(experiment, condition, metric, p_text, r_text, "identical")
    diffs = [_max_abs_diff(a, b) for a, b in zip(pv, rv)]
    size = max((d for d in diffs if d is not None), default=None)
    size_text = f"max |Δ| over seeds {size:.3g}" if size is not None else "values differ"
    if size is not None and None not in diffs and size <= ROUNDING_TOL * max(1.0, _magnitude(pv)):
        return Row(experiment, condition, metric, p_text, r_text, "rounding", size_text)
    lists = all(isinstance(v, list) and v and all(_numeric(x) for x in v) for v in pv + rv)
    if lists and any(len(a) != len(b) for a, b in zip(pv, rv)):
        return Row(experiment, condition, metric, p_text, r_text, "mismatch", "lists of other lengths")
    if len(seeds) >= 2 and None not in seeds and (lists or all(_numeric(v) for v in pv + rv)):
        from priorlib.stats import aggregate

        ps = [float(np.mean(v)) for v in pv] if lists else [float(v) for v in pv]
        rs = [float(np.mean(v)) for v in rv] if lists else [float(v) for v in rv]
        ci = aggregate(np.asarray(ps), statistic="mean")
        mean = float(np.mean(rs))
        inside = ci.low <= mean <= ci.high or (ci.low == ci.high == mean)
        detail = (f"{size_text}; recomputed mean {mean:.4g}, published 95 % CI [{ci.low:.4g}, {ci.high:.4g}]"
                  + (" (a list per seed: compared by each seed's mean)" if lists else ""))
        return Row(experiment, condition, metric, p_text, r_text, "within_ci" if inside else "mismatch", detail)
    return Row(experiment, condition, metric, p_text, r_text, "mismatch", size_text)


def _compare_experiment(name: str, pub: dict[str, Any], rec: dict[str, Any]) -> list[Row]:
    rows: list[Row] = []
    groups: dict[tuple[str, str], tuple[dict, dict]] = defaultdict(lambda: ({}, {}))
    for side, doc in ((0, pub), (1, rec)):
        for key, metrics in doc.get("units", {}).items():
            condition, seed = split_key(key)
            for metric, value in _leaves(metrics).items():
                groups[(condition, metric)][side][seed] = value
    for (condition, metric), (p, r) in groups.items():
        if not p:
            rows.append(Row(name, condition, metric, "—", f"{len(r)} unit(s)", "missing", "not in the published file"))
            continue
        rows.append(_compare_group(name, condition, metric, p, r))
    ps, rs = _leaves(pub.get("summary") or {}), _leaves(rec.get("summary") or {})
    for metric in list(dict.fromkeys([*ps, *rs])):
        if metric not in ps or metric not in rs:
            rows.append(Row(name, "summary", metric, _fmt(ps.get(metric, "—")), _fmt(rs.get(metric, "—")), "missing"))
        else:
            row = _compare_group(name, "summary", metric, {None: ps[metric]}, {None: rs[metric]})
            units_moved = any(r.match not in ("identical", "rounding") for r in rows)
            if row.match == "mismatch" and units_moved:
                # a summary aggregates the experiment's units: it moves with them, which the unit rows judge
                row.match, row.detail = "derived_differs", f"{row.detail}; an aggregate of the units above"
            rows.append(row)
    return rows


def _compare_curves(name: str, pub: Path, rec: Path, units_moved: bool) -> list[Row]:
    if not pub.exists() and not rec.exists():
        return []
    if not pub.exists() or not rec.exists():
        return [Row(name, "curves", pub.name, "present" if pub.exists() else "—", "present" if rec.exists() else "—",
                    "missing")]
    with np.load(pub) as a, np.load(rec) as b:
        keys_a, keys_b = set(a.files), set(b.files)
        same = [k for k in sorted(keys_a & keys_b) if a[k].shape == b[k].shape and np.array_equal(a[k], b[k])]
        differ = sorted((keys_a & keys_b) - set(same))
        size = max((_max_abs_diff(a[k], b[k]) or 0.0 for k in differ), default=0.0)
        scale = max((float(np.nanmax(np.abs(a[k]))) for k in differ if a[k].size), default=1.0)
    text = f"{len(keys_a)} curves"
    if keys_a != keys_b:
        return [Row(name, "curves", pub.name, text, f"{len(keys_b)} curves", "missing",
                    f"only one side: {sorted(keys_a ^ keys_b)[:5]}")]
    if not differ:
        return [Row(name, "curves", pub.name, text, text, "identical")]
    if size <= ROUNDING_TOL * max(1.0, scale):
        return [Row(name, "curves", pub.name, text, text, "rounding",
                    f"{len(differ)} of {len(keys_a)} curves differ by at most {size:.3g}")]
    if not units_moved:        # every unit metric identical, yet the curves moved: nothing explains it
        return [Row(name, "curves", pub.name, text, text, "mismatch",
                    f"{len(differ)} of {len(keys_a)} curves differ (max |Δ| {size:.3g}) behind identical unit metrics")]
    # curves are per-seed learning curves: their differences are judged through the unit metrics they feed
    return [Row(name, "curves", pub.name, text, text, "derived_differs",
                f"{len(differ)} of {len(keys_a)} curves differ (max |Δ| {size:.3g}); judged through the unit metrics")]


def _compare_claims(pub: dict[str, Any], rec: dict[str, Any]) -> list[Row]:
    rows = []
    rc = {c["id"]: c for c in rec.get("claims", [])}
    for c in pub.get("claims", []):
        other = rc.get(c["id"])
        if other is None:
            rows.append(Row("claims", c["id"], "verdict", c["verdict"], "—", "missing"))
            continue
        same_ours = json.dumps(c.get("ours"), sort_keys=True) == json.dumps(other.get("ours"), sort_keys=True)
        match = "identical" if (c["verdict"] == other["verdict"] and same_ours) else \
            "same_verdict" if c["verdict"] == other["verdict"] else "mismatch"
        detail = "" if match == "identical" else "other numbers" if match == "same_verdict" else "the verdict changed"
        rows.append(Row("claims", c["id"], "verdict", c["verdict"], other["verdict"], match, detail))
    return rows


def verify_chapter(chapter: str, published_root: Path, recomputed_root: Path,
                   profile: str = PUBLISHED_PROFILE) -> list[Row]:
    """Every row comparing one chapter's recomputed results with the published ones."""
    pub_dir, rec_dir = published_root / chapter / profile, recomputed_root / chapter / profile
    if not rec_dir.exists():
        return [Row("—", "", "results folder", repo_path(pub_dir), "—", "missing", f"no {repo_path(rec_dir)}")]
    rows: list[Row] = []
    names = sorted({p.stem for p in pub_dir.glob("*.json")} | {p.stem for p in rec_dir.glob("*.json")})
    for name in names:
        p, r = pub_dir / f"{name}.json", rec_dir / f"{name}.json"
        if not p.exists() or not r.exists():
            rows.append(Row(name, "", "file", "present" if p.exists() else "—", "present" if r.exists() else "—",
                            "missing"))
            continue
        if name == "claims":
            rows += _compare_claims(read_json(p), read_json(r))
        else:
            exp_rows = _compare_experiment(name, read_json(p), read_json(r))
            moved = any(x.match not in ("identical", "rounding") and x.condition != "summary" for x in exp_rows)
            rows += exp_rows + _compare_curves(name, p.with_suffix(".npz"), r.with_suffix(".npz"), moved)
    return rows


def verify_run_dir(run_dir: Path, chapters: list[str], published_root: Path = RESULTS_DIR) -> Verification:
    """Compare ``run_dir/results`` (written by ``reproduce``) with the published results of ``chapters``."""
    result = Verification(repo_path(run_dir))
    commits: set[str] = set()
    for ch in chapters:
        result.chapters[ch] = verify_chapter(ch, published_root, Path(run_dir) / "results")
        for path in sorted((Path(run_dir) / "results" / ch).glob("*/*.json")):
            commits |= set(read_json(path).get("provenance", {}).get("unit_commit", {}).values())
    result.recomputed_at = sorted(commits)
    return result


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def write_verification(result: Verification, out_dir: Path = VERIFY_DIR, wall_time_s: float | None = None,
                       times: dict[str, float] | None = None) -> Path:
    """Write ``README.md`` (a table per chapter: what, published, recomputed, match) and ``verification.json``."""
    from priorlib.report.provenance import provenance

    prov = provenance()
    counts = result.counts()
    previous = out_dir / "verification.json"
    if wall_time_s is None and previous.exists():       # `verify` alone: keep the recomputation's wall times
        old = read_json(previous)
        if old.get("run_dir") == result.run_dir:
            wall_time_s, times = old.get("wall_time_s"), old.get("chapter_wall_time_s")
            result.failed = result.failed or old.get("failed") or {}
    at = ", ".join(f"`{c[:12]}`" for c in result.recomputed_at) or "—"
    numerics = prov.get("numerics", {})
    lines = ["# Verification: recomputed vs published results", "",
             f"Recomputed into `{result.run_dir}` by `python -m priorlib reproduce` (units computed at commit {at}) "
             f"on `{platform.platform()}`, CPU `{numerics.get('cpu', '?')}`, numerics "
             f"`{numerics.get('mode', 'pinned')}`; compared with the published `data/results/<chapter>/default/`, "
             "outside `provenance`.", ""]
    if result.failed:
        lines += ["**Recomputation failed for " + ", ".join(f"`{k}`" for k in result.failed) + "**: "
                  + "; ".join(f"{k}: {v}" for k, v in result.failed.items())
                  + ". Its finished units are compared below; the rest are `missing`.", ""]
    lines += [
             f"**{result.summary_line()}.** `identical`: equal bit for bit; `rounding`: no value moved by more than "
             f"{ROUNDING_TOL:g} of its size (the last bits of a float); `within_ci`: not bit-identical, but the "
             "recomputed mean over the seeds lies inside the 95 % Student-t interval of the published seeds' mean; "
             "`same_verdict`: a claim with the same verdict from other numbers; `derived_differs`: a summary or curves "
             "file that is not bit-identical (it aggregates the runs, which the unit rows judge); `mismatch`: none of "
             "these, with its size (a changed verdict is always one); `missing`: present on one side only.", ""]
    if wall_time_s is not None:
        lines += [f"Wall time of the recomputation: {wall_time_s:.0f} s"
                  + (" (" + ", ".join(f"{k} {v:.0f} s" for k, v in (times or {}).items()) + ")" if times else "")
                  + ".", ""]
    for ch, rows in result.chapters.items():
        c = {m: sum(r.match == m for r in rows) for m in MATCHES}
        lines += [f"## {ch}", "", ", ".join(f"{v} {k}" for k, v in c.items() if v) or "nothing compared", "",
                  "| experiment | condition | metric | published | recomputed | match | detail |",
                  "|---|---|---|---|---|---|---|"]
        order = {m: i for i, m in enumerate(("mismatch", "missing", "same_verdict", "within_ci", "derived_differs",
                                              "rounding", "identical"))}
        for r in sorted(rows, key=lambda r: order[r.match]):
            lines.append("| " + " | ".join(_cell(x) for x in (r.experiment, r.condition, r.metric, r.published,
                                                                 r.recomputed, f"**{r.match}**" if r.match in
                                                                 ("mismatch", "missing") else r.match, r.detail))
                         + " |")
        lines.append("")
    out_dir.mkdir(parents=True, exist_ok=True)
    write_json(out_dir / "verification.json", {"run_dir": result.run_dir, "counts": counts,
                                                "all_matched": result.all_matched, "failed": result.failed,
                                                "recomputed_at": result.recomputed_at,
                                                "wall_time_s": wall_time_s, "chapter_wall_time_s": times,
                                                "chapters": {ch: [asdict(r) for r in rows]
                                                             for ch, rows in result.chapters.items()},
                                                "provenance": prov}, volatile=("provenance",))
    out = out_dir / "README.md"
    write_if_changed(out, ("\n".join(lines).rstrip() + "\n").encode())
    return out
