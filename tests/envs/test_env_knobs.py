"""Chapter 4's env knobs: a subset of a map's targets, a light schedule inside an episode (2-D world, batched
world and pybullet twin), and maps given as a JSON path or a MapSpec."""

import json

import gymnasium as gym
import numpy as np
import pytest

import priorlib.envs  # noqa: F401 - registers the envs
from priorlib.envs.maps import MAPS_DIR, load_map
from priorlib.envs.task import NavConfig
from priorlib.envs.vec import BatchedNavVecEnv

CAM = {"camera": True, "obs_keys": ("camera", "lidar"), "lidar_beams": 40, "map": "ch4_env1", "map_starts": True}


def test_targets_come_only_from_the_chosen_map_targets():
    targets = load_map("ch4_env1").targets
    env = gym.make("priorlib/NavDiscrete-v0", map="ch4_env1", map_target_ids=(0, 2)).unwrapped
    seen = {tuple(np.round(env.reset(seed=s)[1]["target"], 6)) for s in range(30)}
    assert seen == {tuple(np.round(targets[0], 6)), tuple(np.round(targets[2], 6))}
    one = gym.make("priorlib/NavDiscrete-v0", map="ch4_env1", map_target_ids=[1]).unwrapped
    for s in range(5):
        one.reset(seed=s)
        np.testing.assert_allclose(one.target, targets[1])


@pytest.mark.parametrize("ids", [(3,), (0, 0), (-1,)])
def test_bad_map_target_ids_name_themselves(ids):
    with pytest.raises(ValueError, match="map_target_ids"):
        NavConfig.from_kwargs(map="ch4_env1", map_target_ids=ids)


def _images(env_kwargs, actions, seed=3):
    env = gym.make("priorlib/NavDiscrete-v0", **env_kwargs)
    obs, _ = env.reset(seed=seed)
    out = [obs["camera"]]
    for a in actions:
        obs, _, term, trunc, _ = env.step(a)
        assert not (term or trunc)
        out.append(obs["camera"])
    return np.asarray(out)


def test_the_light_schedule_darkens_exactly_the_scheduled_steps_in_the_2d_world():
    actions = [1] * 8                                        # turn in place: never crashes, never arrives
    lit = _images(CAM, actions)
    dark = _images(CAM | {"light": 0.05}, actions)
    sched = _images(CAM | {"light_schedule": ((3, 6, 0.05),)}, actions)
    for t in range(len(actions) + 1):
        np.testing.assert_array_equal(sched[t], dark[t] if 3 <= t < 6 else lit[t], err_msg=f"step {t}")
    assert dark.mean() < 0.2 * lit.mean()


def test_batched_robots_at_different_steps_see_their_own_light():
    venv = BatchedNavVecEnv(2, seed=0, **CAM, light_schedule=((1, 3, 0.0),))
    venv.reset()
    venv.task.steps[:] = [0, 1]                             # robot 1 is inside the dark interval, robot 0 not
    obs = venv.task.observe(venv.rng)
    assert obs["camera"][1].max() == 0 and obs["camera"][0].max() > 0


def test_the_light_schedule_darkens_the_twin_camera_too():
    env = gym.make("priorlib/NavDiscreteBullet-v0", **CAM, light_schedule=((2, 4, 0.05),))
    obs, _ = env.reset(seed=0)
    means = [obs["camera"].mean()]
    for _ in range(5):
        obs, *_ = env.step(1)
        means.append(obs["camera"].mean())
    env.close()
    lit = [means[t] for t in (0, 1, 4, 5)]
    assert max(means[2], means[3]) < 0.5 * min(lit)


@pytest.mark.parametrize("item", [(5, 5, 0.1), (-1, 3, 0.1), (0, 3, 1.5), (0, 3)])
def test_bad_light_schedules_are_refused(item):
    with pytest.raises(ValueError, match="light_schedule"):
        NavConfig.from_kwargs(camera=True, light_schedule=(item,))
    with pytest.raises(ValueError, match="needs camera=True"):
        NavConfig.from_kwargs(light_schedule=((0, 3, 0.1),))


def test_a_map_json_path_or_a_mapspec_works_as_map(tmp_path):
    path = tmp_path / "my_room.json"
    data = json.loads((MAPS_DIR / "ch4_env1.json").read_text()) | {"name": "my_room"}
    path.write_text(json.dumps(data))
    env = gym.make("priorlib/NavDiscrete-v0", map=str(path), map_starts=True).unwrapped
    assert env.task.spec.name == "my_room"
    assert env.task.spec.walls == load_map("ch4_env1").walls
    spec = load_map("ch4_env1")
    assert gym.make("priorlib/NavDiscrete-v0", map=spec).unwrapped.task.spec is spec
    missing = tmp_path / "nowhere" / "room.json"
    with pytest.raises(FileNotFoundError, match="nowhere"):
        gym.make("priorlib/NavDiscrete-v0", map=str(missing))
    with pytest.raises(ValueError, match="unknown map 'no_such_room'"):
        gym.make("priorlib/NavDiscrete-v0", map="no_such_room")
