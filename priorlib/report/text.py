"""Fixed-width text tables for notebooks and notes (deterministic, so nbval can check them)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any


def text_table(header: Sequence[str], rows: Sequence[Sequence[Any]], formats: Sequence[str] | None = None,
               align: str | None = None) -> str:
    """A fixed-width text table: ``formats`` per column (format specs such as ``".3f"``; ``""`` for str());
    ``align`` one of ``<`` / ``>`` per column (default: first column left, the rest right)."""
    n = len(header)
    formats = list(formats) if formats is not None else [""] * n
    align = align or "<" + ">" * (n - 1)
    if len(formats) != n or len(align) != n or any(a not in "<>" for a in align):
        raise ValueError(f"need one format and one of '<'/'>' per column ({n}), got {formats} and {align!r}")
    cells = []
    for row in rows:
        if len(row) != n:
            raise ValueError(f"row {list(row)} has {len(row)} cells, the header {n}")
        cells.append(["–" if v is None else format(v, f) if f else str(v) for v, f in zip(row, formats)])
    widths = [max([len(h)] + [len(r[i]) for r in cells]) for i, h in enumerate(header)]

    def line(values: Sequence[str]) -> str:
        return "  ".join(f"{v:{a}{w}}" for v, a, w in zip(values, align, widths)).rstrip()

    return "\n".join([line(header)] + [line(r) for r in cells])
