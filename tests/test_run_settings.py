"""RunSettings: the profile fields one kind of unit reads, and a unit that keeps only those."""

from __future__ import annotations

import copy
import dataclasses
import pickle

import pytest

from priorlib.profiles import RunSettings
from priorlib.report.store import Unit, UnitKey


@dataclasses.dataclass(frozen=True)
class Prof:
    name: str = "smoke"
    steps: int = 100
    n_envs: int = 4
    seeds: tuple[int, ...] = (0, 1)
    big: tuple[int, ...] = tuple(range(1000))

    def steps_per_env(self) -> int:
        return self.steps // self.n_envs

    @property
    def first_seed(self) -> int:
        return self.seeds[0]


@dataclasses.dataclass(frozen=True)
class OneUnit(Unit):
    run: str
    seed: int
    settings: RunSettings
    condition_fields = ("run",)
    reads = ("steps", "n_envs")


def test_settings_read_like_the_profile_and_hold_only_their_fields():
    s = RunSettings(Prof(), ("steps", "n_envs"))
    assert (s.steps, s.n_envs) == (100, 4)
    assert s.fields == ("n_envs", "steps")
    assert s.steps_per_env() == 25                        # the profile's methods read through the settings
    with pytest.raises(AttributeError, match=r"hold only \['n_envs', 'steps'\]; it read 'big'"):
        s.big
    with pytest.raises(AttributeError, match="'seeds'"):  # a property reading an undeclared field fails too
        s.first_seed
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.steps = 5


def test_settings_refuse_unknown_fields_and_non_profiles():
    with pytest.raises(ValueError, match=r"Prof has no field\(s\) \['stepz'\]"):
        RunSettings(Prof(), ("steps", "stepz"))
    with pytest.raises(TypeError, match="a profile"):
        RunSettings({"steps": 1}, ("steps",))
    with pytest.raises(TypeError, match="a profile"):
        RunSettings(Prof, ("steps",))


def test_settings_compare_hash_copy_and_pickle_by_value():
    a, b = RunSettings(Prof(), ("steps",)), RunSettings(Prof(big=()), ("steps",))
    assert a == b and hash(a) == hash(b)                  # a field the settings do not hold makes no difference
    assert a != RunSettings(Prof(steps=7), ("steps",)) and a != RunSettings(Prof(name="full"), ("steps",))
    for c in (pickle.loads(pickle.dumps(a)), copy.deepcopy(a), copy.copy(a)):
        assert c == a and c.steps == 100
    assert len(pickle.dumps(a)) < len(pickle.dumps(Prof())) / 5


def test_a_unit_given_the_profile_keeps_only_its_reads():
    u = OneUnit("train", 3, Prof())
    assert isinstance(u.settings, RunSettings) and u.settings.fields == ("n_envs", "steps")
    assert u.key == UnitKey("train", 3)
    assert u == OneUnit("train", 3, Prof(big=(1,), seeds=(5,)))       # identity: the fields its run reads
    assert u != OneUnit("train", 3, Prof(steps=200))
    assert dataclasses.replace(u, seed=4).settings == u.settings
    assert pickle.loads(pickle.dumps(u)) == u


def test_a_unit_refuses_settings_of_other_fields():
    with pytest.raises(ValueError, match=r"OneUnit reads \['n_envs', 'steps'\]; its settings hold \['steps'\]"):
        OneUnit("train", 0, RunSettings(Prof(), ("steps",)))
