import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from priorlib.mdp import (
    ACTIONS,
    ACTIONS8,
    GRID_STATE_NAMES,
    GRIDS,
    PIXEL_GRID_ID,
    PixelGridConfig,
    PixelGridEnv,
    grid_config,
    grid_true_state,
)
from priorlib.mdp.gridworld import MOVES
from priorlib.srl.data import collect_random

RED, GREEN = (255, 0, 0), (0, 200, 0)


def colour_mask(img, rgb):
    return (img == np.array(rgb, dtype=np.uint8)).all(axis=-1)


@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("kwargs", [dict(size=6, actions=4), dict(size=14, actions=8, max_steps=200),
                                    dict(size=5, distractors=3, target_rgb=(230, 200, 0))])
def test_check_env(kwargs):
    check_env(PixelGridEnv(**kwargs))
    env = gym.make(PIXEL_GRID_ID, **kwargs)
    check_env(env.unwrapped)
    assert env.observation_space["image"].shape == (50, 50, 3)
    assert env.action_space.n == kwargs.get("actions", 4)


def test_four_moves_from_an_interior_cell():
    env = PixelGridEnv(size=6, actions=4)
    expected = {0: (2, 1), 1: (2, 3), 2: (1, 2), 3: (3, 2)}  # up, down, left, right from (2, 2)
    assert ACTIONS == ("up", "down", "left", "right")
    for a, cell in expected.items():
        env.reset(seed=0, options={"cell": (2, 2)})
        assert env.step(a)[4]["cell"] == cell
    np.testing.assert_array_equal(env.moves, MOVES)


def test_eight_moves_from_an_interior_cell():
    env = PixelGridEnv(size=14, actions=8)
    assert ACTIONS8[4:] == ("up-left", "up-right", "down-left", "down-right")
    expected = [(5, 4), (5, 6), (4, 5), (6, 5), (4, 4), (6, 4), (4, 6), (6, 6)]
    for a, cell in enumerate(expected):
        env.reset(seed=0, options={"cell": (5, 5)})
        assert env.step(a)[4]["cell"] == cell


@pytest.mark.parametrize("actions", [4, 8])
def test_off_grid_moves_stay(actions):
    env = PixelGridEnv(size=4, actions=actions, target=(1, 1))
    corners = {(0, 0): {"up", "left", "up-left", "up-right", "down-left"},
               (3, 0): {"up", "right", "up-left", "up-right", "down-right"},
               (0, 3): {"down", "left", "up-left", "down-left", "down-right"},
               (3, 3): {"down", "right", "up-right", "down-left", "down-right"}}
    for corner, off in corners.items():
        for a, name in enumerate(env.action_names):
            env.reset(options={"cell": corner})
            cell = env.step(a)[4]["cell"]
            if name in off:  # a diagonal along a border does not slide along it
                assert cell == corner, (corner, name)
            else:
                assert cell != corner and env.inside(cell)


def test_reward_eq_6_13():
    env = PixelGridEnv(size=6)
    assert env.target == (5, 0)
    env.reset(options={"cell": (0, 5)})
    _, r, term, trunc, info = env.step(3)  # right to (1, 5): d = (4 + 5) / 10
    assert (r, term, trunc, info["cell"]) == (pytest.approx(-0.9), False, False, (1, 5))
    assert "outcome" not in info
    env.reset(options={"cell": (4, 1)})
    _, r, term, _, info = env.step(0)  # up to (4, 0): d = 1 / 10
    assert r == pytest.approx(-0.1) and not term
    _, r, term, trunc, info = env.step(3)  # right onto the target
    assert (r, term, trunc, info["outcome"], info["cell"]) == (1.0, True, False, "reached", (5, 0))
    env.reset(options={"cell": (0, 0)})
    assert env.step(2)[1] == pytest.approx(-0.5)  # left into the border: stays, d = 5 / 10
    scaled = PixelGridEnv(size=6, eta=2.0, r_reached=5.0, distance_norm="side")
    scaled.reset(options={"cell": (0, 5)})
    assert scaled.step(3)[1] == pytest.approx(-2.0 * 9 / 6)
    scaled.reset(options={"cell": (4, 0)})
    assert scaled.step(3)[1] == 5.0


def test_timeout_truncation():
    env = PixelGridEnv(size=6, max_steps=3)
    env.reset(options={"cell": (0, 5)})
    for _ in range(2):
        _, _, term, trunc, info = env.step(1)  # down into the border
        assert not term and not trunc and "outcome" not in info
    _, _, term, trunc, info = env.step(1)
    assert (term, trunc, info["outcome"], info["cell"]) == (False, True, "timeout", (0, 5))


def test_reaching_on_the_last_step_is_not_a_timeout():
    env = PixelGridEnv(size=6, max_steps=1)
    env.reset(options={"cell": (4, 0)})
    _, _, term, trunc, info = env.step(3)
    assert term and not trunc and info["outcome"] == "reached"


@pytest.mark.parametrize("size, px, offset", [(6, 8, 1), (14, 3, 4), (5, 10, 0)])
def test_image_colours_at_the_right_cells(size, px, offset):
    env = PixelGridEnv(size=size)
    assert (env.cell_px, env.offset) == (px, offset)
    obs, info = env.reset(options={"cell": (1, size - 1)})
    img = obs["image"]
    assert img.shape == (50, 50, 3) and img.dtype == np.uint8 and obs in env.observation_space
    red, green = colour_mask(img, RED), colour_mask(img, GREEN)
    robot, target = env.cell_slices((1, size - 1)), env.cell_slices(env.target)
    assert red[robot].any() and red.sum() == red[robot].sum()
    assert green[target].any() and green.sum() == green[target].sum()
    assert (img.sum(axis=-1) > 0).sum() == red.sum() + green.sum()  # the rest is black
    assert red[robot].sum() != green[target].sum()  # the triangle is not the square
    assert (img[:offset] == 0).all() and (img[offset + size * px:] == 0).all()


def test_robot_covers_the_target_on_arrival():
    env = PixelGridEnv(size=6)
    env.reset(options={"cell": (4, 0)})
    img = env.step(3)[0]["image"]
    rows, cols = env.cell_slices(env.target)
    assert colour_mask(img, RED)[rows, cols].any() and colour_mask(img, GREEN)[rows, cols].any()


def test_images_identify_cells():
    env = PixelGridEnv(size=6)
    a1 = env.reset(seed=1, options={"cell": (0, 0)})[0]["image"]
    b = env.reset(seed=2, options={"cell": (3, 2)})[0]["image"]
    a2 = env.reset(seed=3, options={"cell": (0, 0)})[0]["image"]
    assert not np.array_equal(a1, b)
    np.testing.assert_array_equal(a1, a2)


def test_cell_images_match_reset_renders():
    for size, actions in [(3, 4), (6, 4), (14, 8)]:
        env = PixelGridEnv(size=size, actions=actions, render_mode="rgb_array")
        cells, images = env.cell_images()
        assert cells.shape == (size * size, 2) and images.shape == (size * size, 50, 50, 3)
        assert images.dtype == np.uint8
        assert len({im.tobytes() for im in images}) == size * size
        for c, im in zip(cells, images):
            if tuple(c) == env.target:
                continue
            obs = env.reset(options={"cell": tuple(c)})[0]["image"]
            np.testing.assert_array_equal(obs, im)
            np.testing.assert_array_equal(env.render(), im)


def test_cell_images_have_no_distractors():
    env = PixelGridEnv(size=5, distractors=3)
    _, images = env.cell_images()
    np.testing.assert_array_equal(images, PixelGridEnv(size=5).cell_images()[1])


def test_distractors_move_but_change_nothing_else():
    def rollout(k):
        env = PixelGridEnv(size=5, distractors=k, max_steps=20)
        rng = np.random.default_rng(0)
        env.reset(seed=11)
        out, moves = [], []
        for _ in range(60):
            before = env.distractor_cells
            _, r, term, trunc, info = env.step(int(rng.integers(4)))
            out.append((r, term, trunc, info["cell"], info.get("outcome")))
            moves.append((before, env.distractor_cells))
            if term or trunc:
                out.append(("reset", env.reset()[1]["cell"]))
        return out, np.array(moves)

    plain, _ = rollout(0)
    busy, moves = rollout(3)
    assert plain == busy
    assert sum(o[0] == "reset" for o in plain) >= 2  # the comparison spans several episodes
    assert moves.shape == (60, 2, 3, 2) and (moves >= 0).all() and (moves < 5).all()
    steps = np.abs(moves[:, 1] - moves[:, 0]).sum(axis=-1)
    assert set(np.unique(steps)) <= {0, 1}  # one cardinal cell per step, or stay
    assert (steps > 0).mean() > 0.5
    assert len({tuple(map(tuple, p)) for p in moves[:, 1]}) > 10


def test_distractors_are_drawn_under_target_and_robot():
    env = PixelGridEnv(size=5, distractors=3)
    obs, _ = env.reset(seed=0)
    colours = {tuple(c) for c in obs["image"].reshape(-1, 3)}
    assert colours - {(0, 0, 0), RED, GREEN} <= {(0, 0, 255), (255, 0, 255), (0, 255, 255)}
    assert len(colours - {(0, 0, 0), RED, GREEN}) >= 1
    env._distractors[:] = [env.target, env.cell, (0, 0)]
    img = env._obs()["image"]
    robot = env.cell_slices(env.cell)
    target = env.cell_slices(env.target)
    assert not colour_mask(img, (0, 0, 255))[target][env._masks["square"]].any()
    assert not colour_mask(img, (255, 0, 255))[robot][env._masks["triangle"]].any()


def test_optimal_steps():
    g6 = PixelGridEnv(**GRIDS["g6"])
    assert g6.optimal_steps((0, 5)) == 10 and g6.optimal_steps((5, 0)) == 0
    g14 = PixelGridEnv(**GRIDS["g14"])
    assert g14.optimal_steps((0, 13)) == 13 and g14.optimal_steps((3, 4)) == 10
    # the spec's means from a uniform start (§3.1): G6 5.14, G5 4.17, G14 8.87
    for env, mean in [(g6, 5.14), (PixelGridEnv(**GRIDS["g5d"]), 4.17), (g14, 8.87)]:
        cells, _ = env.cell_images()
        start = np.array([tuple(c) != env.target for c in cells])
        assert env.optimal_steps(cells[start]).mean() == pytest.approx(mean, abs=0.005)


def test_optimal_steps_are_reachable_greedily():
    for actions in (4, 8):
        env = PixelGridEnv(size=6, actions=actions)
        for start in [(0, 5), (2, 3), (5, 4)]:
            env.reset(options={"cell": start})
            for n in range(1, 20):
                cell = env.cell
                a = min(range(actions), key=lambda a: env.optimal_steps(np.add(cell, env.moves[a]))
                        if env.inside(np.add(cell, env.moves[a])) else 99)
                if env.step(a)[2]:
                    break
            assert n == env.optimal_steps(start)


def test_config_validation():
    for kwargs, field in [(dict(size=1), "size"), (dict(actions=5), "actions"), (dict(distractors=-1), "distractors"),
                          (dict(max_steps=0), "max_steps"), (dict(target=(6, 0)), "target"),
                          (dict(distance_norm="euclid"), "distance_norm"), (dict(size=20), "image_size"),
                          (dict(target_rgb=(0, 0, 0)), "target_rgb"), (dict(robot_rgb=(1, 2)), "robot_rgb"),
                          (dict(eta=float("nan")), "eta")]:
        with pytest.raises(ValueError, match=field):
            PixelGridConfig.from_kwargs(**kwargs)
    with pytest.raises(ValueError, match="actions must be 4 or 8, got 5"):
        PixelGridConfig(actions=5)
    with pytest.raises(ValueError, match="unknown pixel grid parameter.*colour"):
        PixelGridConfig.from_kwargs(colour=1)
    with pytest.raises(ValueError, match="wat"):
        gym.make(PIXEL_GRID_ID, wat=3)
    with pytest.raises(ValueError, match="render_mode"):
        PixelGridEnv(render_mode="human")


def test_config_defaults_and_presets():
    cfg = PixelGridConfig()
    assert (cfg.size, cfg.actions, cfg.target, cfg.target_cell) == (6, 4, None, (5, 0))
    assert (cfg.distractors, cfg.max_steps) == (0, 100)
    assert (cfg.r_reached, cfg.eta, cfg.image_size, cfg.target_rgb, cfg.robot_rgb) == (1.0, 1.0, 50, GREEN, RED)
    assert PixelGridConfig.from_kwargs(target=[2, 3], target_rgb=[1, 2, 3]).target == (2, 3)
    assert grid_config("g14").target_cell == (13, 0)
    assert grid_config("g5d", distractors=0).target_rgb == (230, 200, 0)
    with pytest.raises(ValueError, match="g7"):
        grid_config("g7")
    env = gym.make(PIXEL_GRID_ID, size=14, actions=8)
    assert env.unwrapped.cfg == PixelGridConfig(size=14, actions=8) and env.action_space.n == 8


def test_reset_options():
    env = PixelGridEnv(size=6)
    assert env.reset(options={"cell": (2, 3)})[1]["cell"] == (2, 3)
    assert env.reset(options={"cell": np.array([1, 1])})[1]["cell"] == (1, 1)
    for bad in [(5, 0), (6, 0), (-1, 2), (1,), "ab"]:
        with pytest.raises(ValueError, match="cell"):
            env.reset(options={"cell": bad})
    with pytest.raises(ValueError, match="start"):
        env.reset(options={"start": (1, 1)})
    with pytest.raises(ValueError, match="action"):
        env.step(4)


def test_seeding_and_uniform_starts():
    def starts(seed, **kw):
        env = PixelGridEnv(size=6, **kw)
        first = env.reset(seed=seed)
        return [first[1]["cell"]] + [env.reset()[1]["cell"] for _ in range(20)], first[0]["image"]

    c1, im1 = starts(5)
    c2, im2 = starts(5)
    assert c1 == c2 and np.array_equal(im1, im2)
    assert starts(5, distractors=2)[0] == c1
    assert starts(6)[0] != c1
    env = PixelGridEnv(size=3)
    env.reset(seed=0)
    seen = {env.reset()[1]["cell"] for _ in range(300)}
    assert seen == {(x, y) for x in range(3) for y in range(3)} - {(2, 0)}


def test_collect_random_with_grid_true_state():
    env = gym.make(PIXEL_GRID_ID, size=3)
    data = collect_random(env, 50, seed=0, true_state=grid_true_state)
    assert len(data) == 50 and data.obs["image"].shape == (50, 50, 50, 3) and data.states.shape == (50, 3)
    assert GRID_STATE_NAMES == ("x", "y", "target_distance")
    base = env.unwrapped
    for s in (data.states, data.next_states):
        np.testing.assert_allclose(s[:, 2], [base.distance(c) for c in s[:, :2].astype(int)])
    cont = ~data.dones[:-1]
    np.testing.assert_array_equal(data.states[1:][cont], data.next_states[:-1][cont])
    # replay the same actions: the info cells are the recorded next states
    replay = gym.make(PIXEL_GRID_ID, size=3)
    replay.reset(seed=0)
    cells = []
    for a, done in zip(data.actions, data.dones):
        _, r, term, trunc, info = replay.step(a)
        cells.append(info["cell"])
        if term or trunc:
            replay.reset()
    np.testing.assert_array_equal(np.array(cells), data.next_states[:, :2])
    # each image shows the robot on its recorded cell
    cells_all, images = base.cell_images()
    lookup = {im.tobytes(): tuple(c) for c, im in zip(cells_all, images)}
    assert [lookup[im.tobytes()] for im in data.obs["image"]] == [tuple(c) for c in data.states[:, :2].astype(int)]


def test_grid_true_state_rejects_other_envs():
    from priorlib.mdp import GRIDWORLD_ID
    with pytest.raises(TypeError, match="PixelGridEnv"):
        grid_true_state(gym.make(GRIDWORLD_ID))
