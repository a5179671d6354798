"""The 40 rows of the thesis's results list (``data/thesis/claims.md``): id, chapter, kind and text."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from priorlib.paths import DATA_DIR

CLAIMS_FILE = DATA_DIR / "thesis" / "claims.md"


@dataclass(frozen=True)
class ThesisRow:
    """One row of ``claims.md``: its id, the chapter that runs it (``ch04``…), its kind there and its text."""

    id: str
    chapter: str
    kind: str
    text: str


def chapter_of(claim_id: str) -> str:
    """The chapter key of a claim id: ``"4.fig4.5"`` → ``"ch04"``."""
    head = claim_id.split(".", 1)[0]
    if not head.isdigit():
        raise ValueError(f"claim id {claim_id!r} does not start with a chapter number")
    return f"ch{int(head):02d}"


@lru_cache(maxsize=4)
def thesis_rows(path: Path = CLAIMS_FILE) -> tuple[ThesisRow, ...]:
    """Every row of the claims tables, in the file's order; FileNotFoundError names a missing file."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no thesis claims list at {path}")
    rows = []
    for line in path.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else []
        if len(cells) < 3 or cells[0] in ("id", "") or set(cells[0]) <= {"-"}:
            continue
        rows.append(ThesisRow(cells[0], chapter_of(cells[0]), cells[1], " | ".join(cells[2:])))
    ids = [r.id for r in rows]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"duplicate claim ids in {path}: {dup}")
    return tuple(rows)
