"""Selecting and overriding a chapter's run profiles (frozen dataclasses)."""

from __future__ import annotations

import dataclasses
import types
import typing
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
    """Copy ``profile`` with the non-None ``changes``; unknown field names, and values of the wrong type for their
    field (an ``int`` field given ``"abc"``, a ``float`` one given a list), raise ValueError naming the field."""
    fields = {f.name for f in dataclasses.fields(profile)}  # type: ignore[arg-type]
    unknown = sorted(set(changes) - fields)
    if unknown:
        raise ValueError(f"unknown profile field(s) {unknown}; allowed: {sorted(fields)}")
    hints = typing.get_type_hints(type(profile))
    changes = {k: _coerce(k, v, hints.get(k)) for k, v in changes.items() if v is not None}
    return dataclasses.replace(profile, **changes)  # type: ignore[type-var]


def _coerce(name: str, value: Any, hint: Any) -> Any:
    """``value`` checked against a profile field's type (ints are accepted for floats, lists for tuples)."""
    def fail(kind: str) -> ValueError:
        return ValueError(f"{name} must be {kind}, got {value!r}")

    if hint is bool:
        if not isinstance(value, bool):
            raise fail("True or False")
    elif hint is int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise fail("an integer")
    elif hint is float:
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise fail("a number")
        value = float(value)
    elif hint is str:
        if not isinstance(value, str):
            raise fail("a string")
    elif typing.get_origin(hint) is tuple:
        args = typing.get_args(hint)
        item = args[0] if args else None
        if not isinstance(value, (list, tuple)):
            raise fail(f"a list such as {[0, 1] if item is int else ['a', 'b']}")
        if item in (int, str) and not all(isinstance(v, item) and not isinstance(v, bool) for v in value):
            raise fail(f"a list of {'integers' if item is int else 'strings'}")
        value = tuple(value)
    return value


def check_seeds(seeds: Any) -> None:
    """ValueError unless ``seeds`` is a non-empty sequence of distinct integers >= 0."""
    if not seeds or not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds):
        raise ValueError(f"seeds must be a non-empty list of integers, got {seeds!r}")
    if min(seeds) < 0:
        raise ValueError(f"seeds must be integers >= 0, got {list(seeds)}")
    dup = sorted({s for s in seeds if list(seeds).count(s) > 1})
    if dup:
        raise ValueError(f"seeds must be distinct, got {list(seeds)} (repeated: {dup})")


def check_counts(profile: Any, names: tuple[str, ...]) -> None:
    """ValueError naming the first field of ``names`` that is not an integer >= 1."""
    for name in names:
        value = getattr(profile, name)
        if not isinstance(value, int) or isinstance(value, bool):
            raise ValueError(f"{name} must be an integer, got {value!r}")
        if value < 1:
            raise ValueError(f"{name} must be >= 1, got {value}")


def check_beside(primary: str, beside: Any, allowed: tuple[str, ...], what: str) -> None:
    """A learner's ``primary`` settings and the ``beside`` ones trained next to it: each a name of ``allowed``, none
    repeating the primary; ValueError names ``what`` (e.g. "DQN") and the offending names."""
    bad = [d for d in (primary,) + tuple(beside) if d not in allowed]
    if bad:
        raise ValueError(f"unknown {what} settings {bad}; available: {', '.join(allowed)}")
    if primary in beside:
        raise ValueError(f"the {what} settings beside repeat the primary ones {primary!r}")


def seeds_override(seeds: Any) -> tuple[int, ...] | None:
    """A notebook's ``seeds`` parameter as a profile override (None keeps the profile's seeds)."""
    if seeds is None:
        return None
    if not isinstance(seeds, (list, tuple)):
        raise ValueError(f"seeds must be a list of integers such as [0, 1, 2], got {seeds!r}")
    return tuple(seeds)




class RunSettings:
    """The fields of a profile that one kind of unit's run reads, and no other: what a unit carries instead of the
    whole profile (so that a unit's spec says what its run depends on, and pickles small to a worker).

    It reads like the profile (``settings.n_envs``; the profile's methods and properties too, which read their
    fields through it) and stands in for it in the functions a run calls; reading a field it does not hold raises
    AttributeError naming the field and the ones it holds, so a run that starts to read a new profile field fails
    at once until its unit declares the field (``Unit.reads``). Frozen, compared and hashed by its values,
    picklable."""

    __slots__ = ("_profile_type", "_name", "_values")

    def __init__(self, profile: Any, fields: typing.Iterable[str]):
        fields = tuple(fields)
        if not dataclasses.is_dataclass(profile) or isinstance(profile, type):
            raise TypeError(f"RunSettings takes a profile (a dataclass instance), got {profile!r}")
        known = {f.name for f in dataclasses.fields(profile)}
        unknown = sorted(set(fields) - known)
        if unknown:
            raise ValueError(f"{type(profile).__name__} has no field(s) {unknown}; its fields: {sorted(known)}")
        object.__setattr__(self, "_profile_type", type(profile))
        object.__setattr__(self, "_name", getattr(profile, "name", None))
        object.__setattr__(self, "_values", {f: getattr(profile, f) for f in sorted(set(fields))})

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name in RunSettings.__slots__:     # copy/pickle probes, an unset slot
            raise AttributeError(name)
        if name in self._values:
            return self._values[name]
        member = getattr(self._profile_type, name, None)
        if isinstance(member, property):
            return member.fget(self)  # type: ignore[misc]
        if callable(member) and not isinstance(member, type):
            return types.MethodType(member, self)
        raise AttributeError(f"this run's settings from {self._profile_type.__name__} {self._name!r} hold only "
                             f"{sorted(self._values)}; it read {name!r}: add it to the unit's `reads`")

    def __setattr__(self, name: str, value: Any) -> None:
        raise dataclasses.FrozenInstanceError(f"cannot assign to field {name!r} of RunSettings")

    @property
    def fields(self) -> tuple[str, ...]:
        """The names it holds, sorted."""
        return tuple(self._values)

    def _identity(self) -> tuple[Any, ...]:
        return self._profile_type, self._name, tuple(self._values.items())

    def __eq__(self, other: object) -> bool:
        return isinstance(other, RunSettings) and self._identity() == other._identity()

    def __hash__(self) -> int:
        return hash(self._identity())

    def __repr__(self) -> str:
        return (f"RunSettings({self._profile_type.__name__} {self._name!r}: "
                + ", ".join(f"{k}={v!r}" for k, v in self._values.items()) + ")")

    def __getstate__(self) -> tuple[Any, ...]:
        return self._profile_type, self._name, self._values

    def __setstate__(self, state: tuple[Any, ...]) -> None:
        for slot, value in zip(RunSettings.__slots__, state):
            object.__setattr__(self, slot, value)
