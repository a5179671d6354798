"""Chapter 9's curiosity reward (Eq. 9.3 with Algorithm 10's novelty rule) on hand-made positions."""

from __future__ import annotations

import numpy as np
import pytest

from priorlib.rewards.curiosity import CuriosityConfig, CuriosityReward, NoveltyBuffer


def test_a_novel_position_pays_alpha_times_its_mean_distance_and_joins_the_buffer():
    cur = CuriosityReward(CuriosityConfig(k=1.8, alpha=2.0))
    cur.start(np.array([0.0, 0.0]))
    r, novel = cur.step(np.array([3.0, 4.0]), min_range=2.0)          # 5 m from the start
    assert novel and r == pytest.approx(2.0 * 5.0)
    r, novel = cur.step(np.array([0.0, 4.0]), min_range=2.0)          # 4 m from the start, 3 m from (3, 4)
    assert novel and r == pytest.approx(2.0 * (4.0 + 3.0) / 2)        # averaged over the M = 2 elements held
    assert len(cur.buffer) == 3


def test_a_position_within_k_of_any_element_pays_nothing_and_is_not_stored():
    cur = CuriosityReward(CuriosityConfig(k=1.8))
    cur.start(np.array([0.0, 0.0]))
    cur.step(np.array([5.0, 0.0]), 2.0)
    r, novel = cur.step(np.array([5.0, 1.7]), 2.0)                    # 1.7 m from (5, 0): not novel
    assert (r, novel) == (0.0, False) and len(cur.buffer) == 2
    r, novel = cur.step(np.array([1.0, 1.0]), 2.0)                    # 1.41 m from the start
    assert (r, novel) == (0.0, False)
    r, novel = cur.step(np.array([5.0, 1.8]), 2.0)                    # exactly k: novel (distance >= k)
    assert novel and r > 0


def test_positions_near_a_wall_are_not_novel():
    cur = CuriosityReward(CuriosityConfig(wall_distance=0.5))
    cur.start(np.array([0.0, 0.0]))
    assert cur.step(np.array([6.0, 0.0]), min_range=0.49) == (0.0, False)
    assert len(cur.buffer) == 1
    r, novel = cur.step(np.array([6.0, 0.0]), min_range=0.5)
    assert novel and r == pytest.approx(6.0)


def test_the_episodic_buffer_restarts_from_the_start_and_the_persistent_one_keeps_its_points():
    cur = CuriosityReward(CuriosityConfig(episodic=True))
    cur.start(np.array([0.0, 0.0]))
    cur.step(np.array([5.0, 0.0]), 2.0)
    cur.start(np.array([0.0, 0.0]))
    assert len(cur.buffer) == 1
    assert cur.step(np.array([5.0, 0.0]), 2.0)[1]                     # novel again in the new episode
    keep = CuriosityReward(CuriosityConfig(episodic=False))
    keep.start(np.array([0.0, 0.0]))
    keep.step(np.array([5.0, 0.0]), 2.0)
    keep.start(np.array([9.0, 9.0]))                                  # the start does not join a kept buffer
    assert len(keep.buffer) == 2 and keep.step(np.array([5.0, 0.5]), 2.0) == (0.0, False)


def test_a_full_buffer_replaces_a_random_element():
    buf = NoveltyBuffer(3, np.random.default_rng(0))
    for x in range(3):
        buf.add(np.array([10.0 * x, 0.0]))
    before = buf.points.copy()
    buf.add(np.array([99.0, 99.0]))
    assert len(buf) == 3
    changed = np.flatnonzero(~np.all(buf.points == before, axis=1))
    assert len(changed) == 1 and np.array_equal(buf.points[changed[0]], [99.0, 99.0])
    counts = np.zeros(3)
    for seed in range(300):                                           # every slot is the one replaced about 1/3
        b = NoveltyBuffer(3, np.random.default_rng(seed))
        for x in range(3):
            b.add(np.array([float(x), 0.0]))
        b.add(np.array([-1.0, -1.0]))
        counts[int(np.flatnonzero(b.points[:, 0] == -1.0)[0])] += 1
    assert counts.min() > 70


def test_bad_constants_are_refused():
    for kw, word in (({"k": 0}, "k"), ({"alpha": -1}, "alpha"), ({"capacity": 0}, "capacity"),
                     ({"wall_distance": -0.1}, "wall_distance")):
        with pytest.raises(ValueError, match=word):
            CuriosityConfig(**kw)
