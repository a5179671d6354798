"""Maps by name: the files shipped under ``data/maps/`` and seeded procedural rooms and apartments.

A map file ``data/maps/<name>.json`` holds the layout that :meth:`MapSpec.from_dict` reads (see
:mod:`priorlib.envs.mapspec`). Names of the form ``procedural-room-<seed>`` and
``procedural-apartment-<seed>`` are generated on demand by :mod:`priorlib.envs.procedural`.
:func:`load_map` also takes the path of a map JSON file of your own (any string ending in ``.json`` or
holding a ``/``, or a :class:`~pathlib.Path`) and a :class:`MapSpec` itself.

The map data type and its rasters live in :mod:`priorlib.envs.mapspec`, below both this module and the
generator; they are re-exported here, where callers import them from.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

from priorlib.envs import procedural
from priorlib.envs.mapspec import FREE, OCCUPIED, OUTSIDE, Geometry, MapSpec, hex_rgb  # noqa: F401 - re-exported
from priorlib.paths import REPO_ROOT

MAPS_DIR = REPO_ROOT / "data" / "maps"
PROCEDURAL_PREFIXES = ("procedural-room-", "procedural-apartment-")


def available_maps() -> list[str]:
    """Names of the maps shipped under data/maps/ (procedural names are generated on demand)."""
    return sorted(p.stem for p in MAPS_DIR.glob("*.json"))


def is_map_path(name: str | Path) -> bool:
    """True when ``name`` reads as a file path rather than a map name."""
    return isinstance(name, Path) or (isinstance(name, str) and (name.endswith(".json") or "/" in name))


def load_map(name: str | Path | MapSpec) -> MapSpec:
    """The map ``name``: a shipped or procedural map's name (ValueError lists them), a map JSON file's path
    (FileNotFoundError names a missing one), or a MapSpec, returned as it is."""
    if isinstance(name, MapSpec):
        return name
    if is_map_path(name):
        return _load_path(str(Path(name).expanduser().resolve()))
    return _load_named(name)


@lru_cache(maxsize=64)
def _load_path(path: str) -> MapSpec:
    return load_map_file(path)


@lru_cache(maxsize=64)
def _load_named(name: str) -> MapSpec:
    if not isinstance(name, str):
        raise ValueError(f"map must be a name, a path to a map JSON file or a MapSpec, got {name!r}")
    for prefix in PROCEDURAL_PREFIXES:
        if name.startswith(prefix):
            seed_text = name[len(prefix):]
            if not seed_text.isdigit():
                raise ValueError(f"procedural map {name!r} needs an integer seed, e.g. {prefix}0")
            kind = prefix.split("-")[1]
            return procedural.generate(kind, int(seed_text))
    path = MAPS_DIR / f"{name}.json"
    if not path.exists():
        raise ValueError(f"unknown map {name!r}; available: {', '.join(available_maps())}, "
                         f"or {PROCEDURAL_PREFIXES[0]}<seed> / {PROCEDURAL_PREFIXES[1]}<seed>")
    return load_map_file(path)


def load_map_file(path: str | Path) -> MapSpec:
    """Load a map JSON file; FileNotFoundError names a missing path."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"map file {path} does not exist")
    return MapSpec.from_dict(json.loads(path.read_text()))
