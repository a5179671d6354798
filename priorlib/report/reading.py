"""The numbers a notebook's prose quotes, held against its chapter's ``claims.json``.

A notebook's "Reading the results" text is narrative around numbers that the run printed; those numbers are
rendered from ``claims.json`` (:func:`priorlib.report.claims.claims_text`), not typed. What prose still quotes —
every decimal number and percentage — must be a number of ``claims.json`` at the precision the prose gives:
:func:`unmatched_numbers` lists those that are not, and a test fails on any.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

#: A decimal number (0.36, 12.5, −0.06) or a percentage (38 %, 38%, 2.5 %) in prose.
_NUMBER = re.compile(r"(?<![\w.])[-−]?(\d+\.\d+|\d+)(\s?%)?(?![\w.]*\d)")
_IN_JSON = re.compile(r"[-−]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
#: Headings that open a notebook's reading of its results.
READING_MARK = re.compile(r"reading the results", re.IGNORECASE)


def json_numbers(doc: Any) -> list[float]:
    """Every number in a JSON document: its numeric values and the numbers written inside its strings."""
    out: list[float] = []

    def walk(x: Any) -> None:
        if isinstance(x, bool) or x is None:
            return
        if isinstance(x, (int, float)):
            if math.isfinite(x):
                out.append(float(x))
        elif isinstance(x, str):
            out.extend(float(m.replace("−", "-")) for m in _IN_JSON.findall(x))
        elif isinstance(x, dict):
            for k, v in x.items():
                walk(k)
                walk(v)
        elif isinstance(x, (list, tuple)):
            for v in x:
                walk(v)

    walk(doc)
    return out


def prose_numbers(text: str) -> list[tuple[str, float, int, bool]]:
    """The decimals and percentages of ``text``: (as written, value, decimals, is a percentage). Integers that are
    not percentages (episode counts, budgets, figure numbers) are not listed."""
    text = re.sub(r"`[^`]*`", " ", text)                   # code spans: names and commands, not results
    text = re.sub(r"95\s?%\s?(CI|interval|confidence|bootstrap|Student|Welch)", " ", text)   # the level, not a result
    text = re.sub(r"\[[^\]]*\]\([^)]*\)", " ", text)        # links
    text = re.sub(r"(Fig\.|Figs\.|Table|Tables|Eq\.|Eqs\.|Section|Chapter|Env-)\s?[\d.]+(\s?[–-]\s?[\d.]+)?", " ",
                  text)
    out = []
    for m in _NUMBER.finditer(text):
        num, pct = m.group(1), bool(m.group(2))
        if "." not in num and not pct:
            continue
        value = float(num) * (-1 if m.group(0).lstrip()[0] in "-−" else 1)
        out.append((m.group(0).strip(), value, len(num.split(".")[1]) if "." in num else 0, pct))
    return out


def _matches(value: float, decimals: int, pct: bool, pool: list[float]) -> bool:
    tol = 0.5 * 10 ** -decimals + 1e-9
    for v in pool:
        for cand in ((v, 100 * v) if pct else (v, abs(v))):
            if abs(abs(cand) - abs(value)) <= tol:
                return True
    return False


def unmatched_numbers(text: str, claims_doc: Any) -> list[str]:
    """The decimals and percentages of ``text`` that no number of ``claims_doc`` rounds to."""
    pool = json_numbers(claims_doc)
    return [raw for raw, value, d, pct in prose_numbers(text) if not _matches(value, d, pct, pool)]


def reading_cells(notebook: Path) -> list[str]:
    """The markdown of a notebook's reading of its results: every markdown cell from one that says "Reading the
    results" up to the next code cell."""
    cells = json.loads(Path(notebook).read_text())["cells"]
    out, inside = [], False
    for c in cells:
        src = "".join(c["source"])
        if c["cell_type"] != "markdown":
            inside = False
            continue
        if READING_MARK.search(src):
            inside = True
        if inside:
            out.append(src)
    return out
