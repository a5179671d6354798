"""Selecting and overriding a chapter's run profiles (frozen dataclasses)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, TypeVar

T = TypeVar("T")

PROFILE_NAMES = ("smoke", "default", "full")


def select_profile(profiles: Mapping[str, T], name: str) -> T:
    """Return the profile called ``name``; raise ValueError listing the allowed names."""
    if name not in profiles:
        raise ValueError(f"unknown profile {name!r}; allowed: {', '.join(profiles)}")
    return profiles[name]


def override(profile: T, **changes: Any) -> T:
    """Copy ``profile`` with the non-None ``changes``; unknown field names raise ValueError."""
    fields = {f.name for f in dataclasses.fields(profile)}  # type: ignore[arg-type]
    unknown = sorted(set(changes) - fields)
    if unknown:
        raise ValueError(f"unknown profile field(s) {unknown}; allowed: {sorted(fields)}")
    return dataclasses.replace(profile, **{k: v for k, v in changes.items() if v is not None})  # type: ignore[type-var]
