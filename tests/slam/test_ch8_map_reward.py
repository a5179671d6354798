"""Chapter 8's map reward: the interior-normalised Eq. 8.13 term, its two signs, no map term at a timeout, and
known-pose mapping at the RBPF's update cadence (spec ch08 §1.2, §1.3, E8.5)."""

import gymnasium as gym
import numpy as np
import pytest

import priorlib.envs  # noqa: F401
from priorlib.envs.maps import FREE, OCCUPIED, OUTSIDE, load_map
from priorlib.slam.grid import LN2, OccupancyGrid, entropy_eq_8_13, entropy_eq_8_13_interior, ground_truth
from priorlib.slam.mapper import Mapper, SlamConfig
from priorlib.slam.rbpf import RBPFConfig
from priorlib.slam.wrapper import SlamWrapper

SPIN = np.array([0.0, 1.0], np.float32)        # turn on the spot: never crashes, keeps uncovering the room
ANGLES = np.linspace(0, 2 * np.pi, 100, endpoint=False)


def hand_grid() -> tuple[OccupancyGrid, np.ndarray]:
    """A 12 x 10-cell grid whose truth has an OUTSIDE ring of two cells around a walled 8 x 6 interior."""
    g = OccupancyGrid((0.0, 0.0), 0.1, (10, 12))
    truth = np.full(g.shape, OUTSIDE, dtype=np.int8)
    truth[2:8, 2:10] = FREE
    truth[2, 2:10] = truth[7, 2:10] = OCCUPIED
    return g, truth


def envs(max_steps=200, **wrapper_kw):
    """(SlamWrapper env, the same env without SLAM), both without target termination."""
    kw = dict(map="ch8_env1", robot="husarion", lidar_max_range=3.0, max_steps=max_steps, target_terminates=False)
    wrapped = SlamWrapper(gym.make("priorlib/NavContinuous-v0", **kw), {"mode": "known_pose"}, **wrapper_kw)
    return wrapped, gym.make("priorlib/NavContinuous-v0", **kw)


def map_terms(steps, seed=1, **wrapper_kw):
    """Per step: (wrapped reward − plain reward, the mapper's r3_int, the mapper's Eq. 8.13 sum, truncated)."""
    env, plain = envs(**wrapper_kw)
    env.reset(seed=seed)
    plain.reset(seed=seed)
    out = []
    for _ in range(steps):
        _, r, term, trunc, info = env.step(SPIN)
        _, r0, term0, trunc0, _ = plain.step(SPIN)
        assert (term, trunc) == (term0, trunc0) and not term
        out.append((r - r0, info["slam"]["entropy_8_13_interior"], info["slam"]["entropy_8_13"], trunc))
        if trunc:
            break
    return out


# ---- the interior term on hand-made grids ----------------------------------------------------------
def test_interior_term_is_minus_half_ln2_unknown_and_zero_certain():
    g, truth = hand_grid()
    assert entropy_eq_8_13_interior(g, truth) == pytest.approx(-0.5 * LN2, rel=1e-12)
    g.visits[:] = 1
    g.hits[0] = truth == OCCUPIED                  # every cell known, p in {0, 1}
    assert entropy_eq_8_13_interior(g, truth) == 0.0


def test_interior_term_ignores_outside_cells():
    g, truth = hand_grid()
    outside, interior = truth == OUTSIDE, truth != OUTSIDE
    g.visits[0][outside], g.hits[0][outside] = 8, 3     # outside known at p = 3/8: counts in Eq. 8.13, not here
    assert entropy_eq_8_13(g) != pytest.approx(-0.5 * LN2 * g.cells)
    assert entropy_eq_8_13_interior(g, truth) == pytest.approx(-0.5 * LN2, rel=1e-12)
    g.clear()
    g.visits[0][interior] = 1                     # interior certain (free), outside unknown
    assert entropy_eq_8_13(g) == pytest.approx(-0.5 * LN2 * outside.sum())
    assert entropy_eq_8_13_interior(g, truth) == 0.0
    g.visits[0][2:5, 2:10] = 0                    # half the interior (24 of 48 cells) unknown again
    assert entropy_eq_8_13_interior(g, truth) == pytest.approx(-0.25 * LN2, rel=1e-12)


def test_interior_term_refuses_a_bad_truth():
    g, truth = hand_grid()
    with pytest.raises(ValueError, match="no interior cells"):
        entropy_eq_8_13_interior(g, np.full(g.shape, OUTSIDE, dtype=np.int8))
    with pytest.raises(ValueError, match="ground truth shape"):
        entropy_eq_8_13_interior(g, truth[:-1])


def test_running_interior_sum_matches_a_recount(rng):
    spec = load_map("ch8_env1")
    g = OccupancyGrid.for_map(spec, 0.05)
    truth = ground_truth(spec, g)
    g.set_truth(truth)
    n = int((truth != OUTSIDE).sum())
    assert g.interior_cells == n < g.cells
    assert g.stats[0, 3] == pytest.approx(-0.5 * LN2 * n)
    for _ in range(10):
        pose = np.array([*spec.sample_free(rng, 1, 0.3)[0], rng.uniform(-np.pi, np.pi)])
        g.integrate(pose, np.minimum(rng.uniform(0.2, 3.5, 100), 3.0), ANGLES, max_range=3.0)
    assert g.stats[0, 3] / n == pytest.approx(entropy_eq_8_13_interior(g, truth), rel=1e-9)
    assert g.stats[0, 1] == pytest.approx(entropy_eq_8_13(g), rel=1e-9)     # the whole-grid sum as before
    g.clear()
    assert g.stats[0, 3] == pytest.approx(-0.5 * LN2 * n)


@pytest.mark.parametrize("mode", ["known_pose", "rbpf"])
def test_mapper_reports_the_interior_term(mode, rng):
    spec = load_map("ch8_env1")
    m = Mapper(SlamConfig(mode=mode, rbpf=RBPFConfig(particles=4)), spec, ANGLES, 3.0, seed=0)
    assert m.entropy_8_13_interior == pytest.approx(-0.5 * LN2)
    pose = np.array([*spec.sample_free(rng, 1, 0.4)[0], 0.0])
    ranges = np.full(100, 1.0)
    m.reset(pose, ranges, odom_pose=pose)
    for i in range(1, 8):                         # 0.3 rad a step: every step triggers an RBPF update
        p = pose + [0.0, 0.0, 0.3 * i]
        m.step(p, ranges, true_pose=p)
    r3 = m.entropy_8_13_interior
    assert r3 == pytest.approx(entropy_eq_8_13_interior(m.grid, m.truth, m.best), rel=1e-9)
    assert -0.5 * LN2 < r3 < 0


# ---- the sign of the reward --------------------------------------------------------------------------
def test_primary_sign_penalises_the_entropy_left_and_the_literal_sign_pays_it():
    primary = map_terms(25, map_reward="entropy_8_13_interior", map_weight=+1.0)
    literal = map_terms(25, map_reward="entropy_8_13_interior", map_weight=-1.0)
    extra = np.array([e for e, *_ in primary])
    r3 = np.array([r for _, r, *_ in primary])
    np.testing.assert_allclose(extra, r3, atol=1e-9)                 # +λ_H · r3_int, λ_H = 1
    assert np.all(extra < 0) and np.all(extra > -0.5 * LN2)           # a penalty, never more than an unknown map
    assert extra[-1] > extra[0] + 0.01                                # it shrinks as the room is uncovered
    np.testing.assert_allclose([e for e, *_ in literal], -extra, atol=1e-9)   # −λ_H · r3_int: a bonus ...
    assert literal[-1][0] < literal[0][0]                             # ... that falls as the map is learnt


# ---- no map term at a timeout -------------------------------------------------------------------
@pytest.mark.parametrize("map_reward", ["entropy_8_13_interior", "entropy_8_13"])
def test_truncated_step_pays_no_map_term_when_asked(map_reward):
    steps = map_terms(10, max_steps=4, map_reward=map_reward, map_weight=1.0, map_reward_on_truncation=False)
    assert [t for *_, t in steps] == [False, False, False, True]
    col = 1 if map_reward == "entropy_8_13_interior" else 2
    for extra, *terms, _ in steps[:-1]:
        assert extra == pytest.approx(terms[col - 1], abs=1e-9) and extra < 0
    assert steps[-1][0] == 0.0


def test_truncated_step_pays_the_map_term_by_default():
    """Today's behaviour: every step that is not terminated, the timeout included, pays the map term."""
    for map_reward, col in (("entropy_8_13_interior", 1), ("entropy_8_13", 2)):
        steps = map_terms(10, max_steps=4, map_reward=map_reward, map_weight=0.5)
        assert steps[-1][3]
        for s in steps:
            assert s[0] == pytest.approx(0.5 * s[col], abs=1e-9) and s[0] < 0


def test_wrapper_lists_the_interior_reward():
    with pytest.raises(ValueError, match="entropy_8_13_interior"):
        envs(map_reward="entropy_8_13_H")


# ---- known-pose mapping at the RBPF's update cadence --------------------------------------------
def drive(m: Mapper, poses: list[np.ndarray], ranges: np.ndarray) -> list[bool]:
    """Step ``m`` through ``poses`` (odometry = truth); per step whether it integrated, checked on the grid."""
    flags = []
    for p in poses:
        before = m.grid.visits.copy()
        flags.append(m.step(p, ranges, true_pose=p))
        assert flags[-1] == (not np.array_equal(before, m.grid.visits)) or m.rbpf is not None
        assert m.updated == flags[-1]
        if m.rbpf is None:
            np.testing.assert_allclose(m.pose, p)   # the pose follows every step, mapped or not
    return flags


def cadence_drive():
    """Start, five 0.12 m moves ahead, then three 0.1 rad turns on the spot."""
    p0 = np.array([1.0, 1.0, 0.0])
    moves = [p0 + [0.12 * i, 0.0, 0.0] for i in range(1, 6)]
    turns = [moves[-1] + [0.0, 0.0, 0.1 * i] for i in range(1, 4)]
    return p0, moves + turns


def test_cadence_integrates_only_after_a_large_enough_move():
    spec, ranges = load_map("ch8_env1"), np.full(100, 1.0)
    p0, poses = cadence_drive()
    m = Mapper(SlamConfig(mode="known_pose", rbpf_cadence=True), spec, ANGLES, 3.0)
    m.reset(p0, ranges, odom_pose=p0)
    assert m.grid.visits.sum() > 0 and m.updated                      # the first scan is always integrated
    # 0.48 m < 0.5 m: nothing; 0.60 m: integrate; then 0.1, 0.2 rad < 0.25 rad: nothing; 0.3 rad: integrate
    assert drive(m, poses, ranges) == [False] * 4 + [True] + [False, False, True]


def test_cadence_is_the_rbpf_trigger():
    spec, ranges = load_map("ch8_env1"), np.full(100, 1.0)
    p0, poses = cadence_drive()
    flags = {}
    for mode in ("known_pose", "rbpf"):
        m = Mapper(SlamConfig.from_kwargs(mode=mode, rbpf_cadence=True, particles=3, linear_update=0.3),
                   spec, ANGLES, 3.0)
        m.reset(p0, ranges, odom_pose=p0)
        flags[mode] = drive(m, poses, ranges)
    # the thresholds are RBPFConfig's: 0.36 m >= 0.3 m after three moves
    assert flags["known_pose"] == flags["rbpf"] == [False, False, True, False, False, False, False, True]


def test_without_cadence_known_pose_maps_every_step():
    spec, ranges = load_map("ch8_env1"), np.full(100, 1.0)
    p0, poses = cadence_drive()
    m = Mapper(SlamConfig(mode="known_pose"), spec, ANGLES, 3.0)
    assert not m.cfg.rbpf_cadence
    m.reset(p0, ranges, odom_pose=p0)
    assert drive(m, poses, ranges) == [True] * len(poses)
