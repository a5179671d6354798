"""Building frozen config dataclasses from keyword arguments, with errors that name what is wrong."""

from __future__ import annotations

import dataclasses
from typing import Any


def check_keywords(cls: type, kwargs: dict[str, Any], what: str, extra: set[str] | frozenset[str] = frozenset()) -> None:
    """ValueError naming the keywords that are not fields of dataclass ``cls`` (nor in ``extra``), with the allowed ones."""
    allowed = {f.name for f in dataclasses.fields(cls)} | set(extra)
    bad = sorted(set(kwargs) - allowed)
    if bad:
        raise ValueError(f"unknown {what} parameter(s) {', '.join(bad)}; allowed: {', '.join(sorted(allowed))}")


def as_tuples(kwargs: dict[str, Any], names: tuple[str, ...]) -> dict[str, Any]:
    """``kwargs`` with the list values of ``names`` turned into tuples (frozen dataclasses hash their fields)."""
    return {k: tuple(v) if k in names and isinstance(v, list) else v for k, v in kwargs.items()}
