import numpy as np
import pytest

from priorlib.envs import tasks
from priorlib.envs.task import NavConfig


@pytest.mark.parametrize("name", sorted(tasks.TASKS))
def test_every_registered_task_is_a_valid_config(name):
    cfg = NavConfig.from_kwargs(**tasks.task_kwargs(name))
    assert cfg.map and cfg.robot


def test_chapters_take_their_tasks_from_the_registry():
    from priorlib.experiments import ch04, ch05, ch06, ch09

    assert ch04.TASK == tasks.TASKS["ch4_srl"] and ch05.TASK == tasks.TASKS["ch5_srl"]
    assert {**ch06.ARENA, "actions": "discrete8"} == tasks.TASKS["ch6_arena8"]
    assert ch09.task_kwargs() == tasks.TASKS["ch9_explore"]
    assert ch09.task_kwargs("ch9_env2")["map"] == "ch9_env2"


def test_adding_a_task_is_one_entry_and_every_builder_takes_it(monkeypatch):
    monkeypatch.setattr(tasks, "TASKS", dict(tasks.TASKS))
    tasks.register_task("tiny_room", **{**tasks.TASKS["small_room"], "max_steps": 20, "lidar_beams": 8})
    one = tasks.make_env("tiny_room")
    batch = tasks.make_train_env("tiny_room", 3, seed=0)
    try:
        obs, _ = one.reset(seed=0)
        assert obs.shape == batch.observation_space.shape == (8 + 2 + 2,)
        assert np.all(np.abs(obs) <= 1.0)
        assert len(tasks.fixed_pairs("tiny_room", 4)) == 4
    finally:
        one.close()
        batch.close()
    raw = tasks.make_env("tiny_room", flatten=False)
    assert raw.observation_space["lidar"].shape == (8,)
    raw.close()


def test_a_bad_task_is_refused_naming_what_is_wrong(monkeypatch):
    monkeypatch.setattr(tasks, "TASKS", dict(tasks.TASKS))
    with pytest.raises(ValueError, match="registered already"):
        tasks.register_task("small_room", **tasks.TASKS["small_room"])
    with pytest.raises(ValueError, match="needs actions"):
        tasks.register_task("no_actions", map="small_room", robot="husarion")
    with pytest.raises(ValueError, match="lidar_beems"):
        tasks.register_task("typo", map="small_room", robot="husarion", actions="continuous", lidar_beems=8)
    with pytest.raises(ValueError, match="unknown navigation task 'nowhere'"):
        tasks.task_kwargs("nowhere")


def test_env_ids_follow_the_actions_and_the_backend():
    assert tasks.env_id("discrete3") == "priorlib/NavDiscrete-v0"
    assert tasks.env_id("discrete8", "pybullet") == "priorlib/NavDiscrete8Bullet-v0"
    assert tasks.env_id("continuous", "pybullet") == "priorlib/NavContinuousBullet-v0"
    with pytest.raises(ValueError, match="backend"):
        tasks.env_id("continuous", "gazebo")
    with pytest.raises(ValueError, match="no navigation env has actions 'joystick'"):
        tasks.env_id("joystick")
