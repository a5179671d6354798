import numpy as np
import pytest
from gymnasium import spaces

from priorlib.agents.hrl import OptionsEnv, SkillInTaskEnv
from priorlib.envs.pirate.env import PirateEnv
from priorlib.envs.pirate.pipes import PipeNetwork, straight

NET = PipeNetwork([straight(2.0)])
DRIVE = np.array([0.6, -0.6, 0.0, 0.6, -0.6, 0.0] + [1.0] * 6, np.float32)     # clamp and drive ('full' layout)
STILL = np.array([0.6, -0.6, 0.0, 0.6, -0.6, 0.0] + [0.0] * 6, np.float32)


def make_task(max_steps=200):
    task = PirateEnv(network="straight", max_steps=max_steps)
    return task


def test_an_option_runs_30_steps_and_pays_the_discounted_progress():
    task = make_task()
    env = OptionsEnv(task, ["clamp_drive", "clamp_drive"], [lambda o: DRIVE, lambda o: STILL], 30, gamma=0.9)
    env.reset(seed=0, options={"network": NET})
    _, reward, term, trunc, info = env.step(0)
    assert task.steps == 30 and info["option"] == "clamp_drive" and not (term or trunc)
    # the same 30 steps by hand, in a fresh env
    ref = make_task()
    ref.reset(seed=0, options={"network": NET})
    expected = 0.0
    for i in range(30):
        ref.command("clamp_drive", DRIVE)
        expected += 0.9 ** i * ref.advance()[0]
    assert reward == pytest.approx(expected, abs=1e-9) and reward > 0.05
    with pytest.raises(ValueError, match="option 2 out of range"):
        env.step(2)
    task.close()
    ref.close()


def test_an_option_is_cut_short_by_the_end_of_the_episode():
    task = make_task(max_steps=40)
    env = OptionsEnv(task, ["clamp_drive"], [lambda o: DRIVE], 30)
    env.reset(seed=0, options={"network": NET})
    env.step(0)
    _, _, term, trunc, _ = env.step(0)
    assert trunc and not term and task.steps == 40
    task.close()


def test_skill_in_task_env_shows_the_learner_only_its_own_steps():
    task = make_task(max_steps=120)
    # master alternates skill 0 and skill 1; the learner is skill 1
    calls = {"n": 0}

    def master(obs):
        calls["n"] += 1
        return (calls["n"] + 1) % 2
    env = SkillInTaskEnv(task, ["clamp_drive", "clamp_drive"], [lambda o: STILL, None], learner=1, master=master,
                         option_steps=10, skill_action_spaces=[spaces.Box(-1, 1, (12,)), spaces.Box(-1, 1, (12,))])
    env.reset(seed=0, options={"network": NET})
    assert task.steps == 10                 # skill 0 ran first, unseen
    for _ in range(9):
        env.step(DRIVE)
    assert task.steps == 19                 # the learner's own steps
    env.step(DRIVE)
    assert task.steps == 30                 # its option ended: skill 0's next ten ran, unseen, before it returns
    env.step(DRIVE)
    assert task.steps == 31
    task.close()


def test_options_env_needs_one_policy_per_skill():
    with pytest.raises(ValueError, match="one policy per skill"):
        OptionsEnv(make_task(), ["clamp_drive"], [], 30)


def test_a_master_that_never_picks_the_learner_is_reported():
    task = make_task(max_steps=20)
    env = SkillInTaskEnv(task, ["clamp_drive", "clamp_drive"], [lambda o: STILL, None], learner=1,
                         master=lambda o: 0, option_steps=10,
                         skill_action_spaces=[spaces.Box(-1, 1, (12,)), spaces.Box(-1, 1, (12,))])
    with pytest.raises(RuntimeError, match="did not choose skill 'clamp_drive' in 3 episodes"):
        env.reset(seed=0, options={"network": NET}, max_tries=3)
    task.close()


def test_a_task_step_budget_counts_every_simulated_step_the_unseen_ones_too():
    """A skill learning inside the task stops once the task has simulated its budget, counting the steps the other
    (frozen) skill took unseen; a master's budget counts low-level steps, not options."""
    from priorlib.agents.deep import make_agent
    from priorlib.agents.hrl import TaskStepBudget, learn_for_task_steps
    from priorlib.experiments import ch07
    prof = ch07.make_profile("smoke")
    task = make_task(max_steps=60)
    space = spaces.Box(-1, 1, (12,))
    env = SkillInTaskEnv(task, ["clamp_drive", "clamp_drive"], [lambda o: STILL, None], learner=1,
                         master=lambda o: int(task.total_steps // 10) % 2, option_steps=10,
                         skill_action_spaces=[space, space])
    model = make_agent(ch07.ppo_config(prof, "kinematic"), env, seed=0)
    simulated = learn_for_task_steps(model, task, 200)
    assert 200 <= simulated <= 200 + 10                    # the last step may run into the other skill's option
    assert model.num_timesteps < 0.7 * simulated           # the learner saw only its own steps
    opts = OptionsEnv(task, ["clamp_drive"], [lambda o: DRIVE], 30)
    master = make_agent(ch07.master_config(prof, "kinematic"), opts, seed=0)
    simulated = learn_for_task_steps(master, task, 100)
    assert simulated == 120 and master.num_timesteps == 4    # 60-step episodes: every option runs its 30 steps
    with pytest.raises(ValueError, match="budget must be >= 1"):
        TaskStepBudget(task, 0)
    task.close()
