"""A stand-in for a results record (:class:`priorlib.report.store.ExperimentRecord`) built from dicts, for the
claim-rule tests: ``metrics`` and ``curve`` by unit key, the metrics kept as the store keeps them (NaN as None)."""

from __future__ import annotations

from typing import Any


class StoredRecord:
    """``metrics`` / ``curve`` of a results record from dicts keyed by (condition, seed)."""

    def __init__(self, metrics: dict[tuple[str, int], Any], curves: dict[tuple[str, int], dict[str, Any]] | None = None):
        from priorlib.report.files import jsonable as _jsonable

        self._m, self._c = {k: _jsonable(v) for k, v in metrics.items()}, curves or {}

    def metrics(self, key: Any) -> Any:
        return self._m[(key.condition, key.seed)]

    def curve(self, key: Any, name: str) -> Any:
        return self._c[(key.condition, key.seed)][name]
