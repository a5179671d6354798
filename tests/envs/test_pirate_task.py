"""The PIRATE task rules: progress only driving can earn, falls and leaving the pipe end an episode, the
projection follows the robot, one finish rule (priorlib.envs.pirate.task)."""

import numpy as np
import pytest

from priorlib.agents.hrl import OptionsEnv, SkillInTaskEnv
from priorlib.envs.pirate.env import PirateEnv
from priorlib.envs.pirate.expert import ScriptedExpert
from priorlib.envs.pirate.pipes import PipeNetwork, bend, random_network, static_network, straight
from priorlib.envs.pirate.robot import ACTUATORS
from priorlib.envs.pirate.env import CONTROL_DT
from priorlib.envs.pirate.robot import PirateGeometry
from priorlib.envs.pirate.task import (FINISH_MARGIN, GROSS_FACTOR, OFF_CENTRE_LIMIT, PirateTask, credited,
                                       joint_bound, step_bound, step_outcome, wheel_bound)

LIMIT = step_bound(PirateGeometry(), CONTROL_DT)
GROSS = GROSS_FACTOR * LIMIT


def test_the_step_bound_and_the_end_rules():
    assert wheel_bound(12.0, 0.0175, 0.05) == pytest.approx(0.0105)        # wheel rims at full speed
    assert joint_bound(0.09, 1.5, 0.05) == pytest.approx(0.0135)           # a V opening at full joint speed
    assert LIMIT == pytest.approx(0.024)
    assert step_outcome(0.02, 0.03, 1.0, 3.0, LIMIT, slope=0.0) is None
    assert step_outcome(0.05, 0.03, 1.0, 3.0, LIMIT, slope=0.0) is None         # a slip: it goes on, earning 24 mm
    assert step_outcome(-0.05, 0.03, 1.0, 3.0, LIMIT, slope=1.0) is None        # slipping back: it loses 24 mm
    assert step_outcome(0.03, 0.03, 1.0, 3.0, LIMIT, slope=-1.0) == "fell"      # gaining down a riser: a fall
    assert credited(0.05, None, LIMIT) == LIMIT and credited(-0.05, None, LIMIT) == -LIMIT
    assert credited(0.01, None, LIMIT) == 0.01 and credited(0.01, "completed", LIMIT) == 0.01
    assert credited(0.2, "fell", LIMIT) == 0.0 and credited(0.0, "left_pipe", LIMIT) == 0.0
    assert step_outcome(0.01, 0.03, 3.0 - FINISH_MARGIN, 3.0, LIMIT, slope=0.0) == "completed"
    assert step_outcome(GROSS * 1.01, 0.03, 1.0, 3.0, LIMIT, slope=-1.0) == "fell"      # down a riser
    assert step_outcome(-GROSS * 1.01, 0.03, 1.0, 3.0, LIMIT, slope=1.0) == "fell"      # back down a rising pipe
    assert step_outcome(GROSS * 1.01, 0.03, 1.0, 3.0, LIMIT, slope=1.0) == "ejected"    # shot up it
    assert step_outcome(-GROSS * 1.01, 0.03, 1.0, 3.0, LIMIT, slope=0.0) == "ejected"   # along a level pipe
    assert step_outcome(0.0, OFF_CENTRE_LIMIT + 1e-3, 1.0, 3.0, LIMIT, slope=0.0) == "left_pipe"
    assert step_outcome(0.0, 0.03, 1.0, 3.0, LIMIT, slope=0.0, finite=False) == "unstable"
    assert step_outcome(float("nan"), 0.03, 1.0, 3.0, LIMIT, slope=0.0) == "unstable"
    # a fall that jumps to the end of the pipe is a fall, not a completion
    assert step_outcome(0.3, 0.03, 3.0, 3.0, LIMIT, slope=-1.0) == "fell"


def test_the_projection_follows_the_robot_past_a_section_that_comes_close():
    """A U-turn of two tight bends: a point beside the first straight, nearer to the return leg, projects onto
    the first straight when the search starts from there (the whole-pipe search jumps to the return leg)."""
    net = PipeNetwork([straight(1.0), bend("left", 1.5), bend("left", 1.5), straight(1.0)])
    start, p0 = 0.6, net.frame_at(0.6)[0]
    _, hint, _ = net.project(p0)
    beside = p0 + np.array([0.0, 0.2, 0.0])                   # the return leg runs 0.3 m to the left
    s_all, _, _ = net.project(beside)
    s_follow, _, off = net.project(beside, hint, reach=0.1)
    assert s_all > net.sections[0].length + 2 * net.sections[1].arc_length    # jumped to the return leg
    assert s_follow == pytest.approx(start, abs=0.01) and off == pytest.approx(0.2, abs=1e-3)


def test_an_unclamped_robot_falls_down_a_riser_and_earns_nothing_for_it():
    env = PirateEnv(network="static3", max_steps=200)          # static3's second section drops vertically
    env.reset(seed=0, options={"start": 0.95})
    for n in range(1, 200):
        _, reward, term, trunc, info = env.step(np.zeros(12, np.float32))
        assert abs(info["progress"]) <= LIMIT
        if term or trunc:
            break
    riser_end = 0.6 + static_network(3).sections[1].arc_length + 0.5
    assert term and info["outcome"] == "fell" and env.s < riser_end - 0.1   # caught well before the bottom bend
    assert info["progress"] == 0.0 and info["moved"] > LIMIT
    assert env.travelled <= n * LIMIT and info["distance"] == env.travelled
    assert env.travelled < 0.5 * (env.s - 0.95)              # the drop earned under half of what it fell
    with pytest.raises(RuntimeError, match=r"the episode has ended \(fell\)"):
        env.advance()
    travelled, total = env.travelled, env.total_steps
    env.reset(seed=0)                                           # the episode is logged; the next one runs as usual
    assert env.episodes[-1] == (total, travelled, "fell")
    assert env.outcome() is None and env.travelled == 0.0
    env.close()


def test_backing_out_of_the_start_does_not_end_the_clamping_penalty():
    """Clamp Drive's env (Eq. 7.2's penalty every step): reversing every wheel at full speed backs the robot out of the
    open start (left_pipe), and that last step also pays the penalty of every step left to the cap at its worst
    rate, so backing out returns less than holding still clamped for the whole episode (a policy used to learn it)."""
    env = PirateEnv(network="straight", skill="clamp_drive", w_clamp=0.002, max_steps=200)
    env.reset(seed=0)
    reverse = np.zeros(12, np.float32)
    reverse[6:] = -1.0
    rewards = []
    while True:
        _, reward, term, trunc, info = env.step(reverse)
        rewards.append(reward)
        if term or trunc:
            break
    assert term and info["outcome"] == "left_pipe" and env.steps < 150
    worst = 0.002 * env.worst_clamping_reward()
    assert rewards[-1] == pytest.approx(0.002 * env.clamping_reward() + worst * (200 - env.steps))
    assert worst <= min(rewards[:-1])                                    # no step's penalty was worse
    env.reset(seed=0)
    still = sum(env.step(np.zeros(12, np.float32))[1] for _ in range(200))
    assert env.truncated() and sum(rewards) < still < 0
    env.close()


def test_completed_when_the_front_wheel_reaches_the_end():
    env = PirateEnv(network="straight")
    env.reset(seed=0, options={"start": env.world.network.length - FINISH_MARGIN + 0.02})
    _, _, term, trunc, info = env.step(np.zeros(12, np.float32))
    assert term and not trunc and info["outcome"] == "completed" and env.outcome() == "completed"
    env.reset(seed=0, options={"start": env.world.network.length - FINISH_MARGIN - 0.1})
    _, _, term, trunc, info = env.step(np.zeros(12, np.float32))
    assert not term and "outcome" not in info and env.outcome() is None
    env.close()


def test_the_env_the_wrappers_and_the_expert_share_one_task_interface():
    env = PirateEnv(network="static3", max_steps=40)
    assert isinstance(env, PirateTask)
    opts = OptionsEnv(env, ("clamp_drive",), [lambda o: np.zeros(12, np.float32)], option_steps=30)
    opts.reset(seed=0)
    _, _, term, trunc, info = opts.step(0)
    assert not term and not trunc
    _, _, term, trunc, info = opts.step(0)                     # 60 low-level steps > the cap of 40
    assert trunc and not term and info["outcome"] == "timeout" and env.steps == 40
    opts.reset(seed=0, options={"start": 0.95})                 # into the riser: the option ends with the fall
    _, reward, term, trunc, info = opts.step(0)
    assert term and info["outcome"] == "fell" and env.steps < 30 and reward <= env.steps * LIMIT
    skill = SkillInTaskEnv(env, ("clamp_drive",), [None], 0, lambda o: 0, 30, [env.action_space])
    skill.reset(seed=0, options={"start": 0.95})
    for _ in range(30):
        _, _, term, trunc, info = skill.step(np.zeros(12, np.float32))
        if term or trunc:
            break
    assert term and info["outcome"] == "fell"
    env.close()
    env = PirateEnv(network="straight")
    env.reset(seed=0, options={"start": env.world.network.length - FINISH_MARGIN - 0.05})
    assert ScriptedExpert(env).run(3)["outcome"] == "stopped"                  # still clamping
    result = ScriptedExpert(env).run(200)
    assert result["outcome"] == "completed" and result["completed"] and env.finished()
    env.close()


# ---- random and adversarial actions: progress within the wheels' bound, always inside the pipe ---------------
def _policy(name: str, rng: np.random.Generator):
    idx = {a: ACTUATORS.index(a) for a in ACTUATORS}
    held = {"a": None}

    def act(t: int) -> np.ndarray:
        if name == "random":
            return rng.uniform(-1, 1, 12)
        if name == "bang_bang":                                 # every actuator at ±1, redrawn every 10 steps
            if t % 10 == 0:
                held["a"] = rng.choice([-1.0, 1.0], 12)
            return held["a"]
        a = np.zeros(12)                                        # all clamping joints at full torque, wheels forward
        a[idx["J1"]], a[idx["J2"]], a[idx["J4"]], a[idx["J5"]] = 1.0, -1.0, 1.0, -1.0
        a[6:] = 1.0
        if name == "twist":                                     # ... and J3 rolling back and forth at full speed
            a[idx["J3"]] = 1.0 if (t // 8) % 2 == 0 else -1.0
        return a
    return act


BEND_NETWORKS = [PipeNetwork([straight(0.55), bend(d, r), straight(0.9)], name=f"bend-{d}-{r}")
                 for d in ("left", "right", "up", "down") for r in (1.5, 3.0)]      # the tightest and widest radii
RANDOM_NETWORKS = [random_network(np.random.default_rng(100 + k), 5) for k in range(3)]   # 3 of 5 junctions each
POLICIES = ("random", "bang_bang", "squeeze_drive", "twist")


def _drive(env: PirateEnv, net: PipeNetwork, start: float, policy: str, steps: int, seed: int) -> dict:
    env.reset(seed=0, options={"network": net, "start": start})
    act = _policy(policy, np.random.default_rng(seed))
    for t in range(steps):
        env.command("full", np.clip(act(t), -1, 1))
        progress, info = env.advance()
        assert abs(progress) <= LIMIT                           # what the step earns
        if env.finished():
            break
        assert abs(info["moved"]) <= GROSS and info["off_centre"] <= OFF_CENTRE_LIMIT   # else it would have ended
    assert abs(env.travelled) <= (t + 1) * LIMIT
    return {"outcome": env.outcome(), "arc": env.s}


@pytest.mark.parametrize("net", BEND_NETWORKS + RANDOM_NETWORKS, ids=lambda n: n.name)
def test_progress_stays_within_the_actuators_bound_and_the_robot_inside_the_pipe(net):
    """From the start and before each bend, under random and adversarial commands: no step earns more than the
    actuators' bound, no episode earns more than the bound per step, an episode never blows up, a step on which
    the robot is thrown ends the episode, a fall happens only where the pipe has a vertical section, and the robot
    leaves the pipe only out of its open start (backing out), never through a wall."""
    env = PirateEnv(network="static3", max_steps=1000)
    vertical = any(abs(R[2, 0]) > 0.9 for R in net.frames)
    starts = [0.3] + [s0 - 0.12 for _, s0, _ in net.bends()[:1]]
    for i, policy in enumerate(POLICIES):
        for start in starts:
            end = _drive(env, net, start, policy, 120, seed=i)
            where = f"{policy} from {start:.2f} m in {net.name}: {end}"
            assert end["outcome"] != "unstable", where
            assert end["outcome"] != "fell" or vertical, where
            assert end["outcome"] != "left_pipe" or end["arc"] < 0.01, where
    env.close()


def test_a_fall_is_detected_before_the_robot_can_leave_the_pipe():
    """Dropped unclamped at the top of static3's riser and of a riser after a bend: each drop ends as a fall at least
    0.1 m above the bottom of the riser (before the robot hits it at speed), with the robot inside the pipe."""
    env = PirateEnv(network="static3", max_steps=100)
    down = next(n for n in BEND_NETWORKS if n.name == "bend-down-3.0")    # a 3 D bend down into a riser
    for net, start in ((static_network(3), 0.95), (down, 0.55 + down.sections[1].arc_length + 0.1)):
        env.reset(seed=0, options={"network": net, "start": start})
        for n in range(1, 100):
            _, info = env.advance()
            assert info["off_centre"] <= OFF_CENTRE_LIMIT
            if env.finished():
                break
        bottom = net.section_starts[3][2] if len(net.sections) > 3 else net.length
        assert env.outcome() == "fell" and env.s < bottom - 0.1, (net.name, env.outcome(), n, env.s)
    env.close()


def test_a_non_finite_depth_pixel_from_the_renderer_reads_as_out_of_range(monkeypatch):
    """TinyRenderer once returned a non-finite depth with the physics finite; it reached PPO and turned the policy to
    NaN. Such pixels read as the camera's range (1 after scaling); the others are untouched."""
    import pybullet as pb
    env = PirateEnv(network="straight", obs="visual", depth_size=8)
    env.reset(seed=0)
    clean = env.depth_image()
    real = pb.getCameraImage

    def glitch(*args, **kw):
        w, h, rgb, z, seg = real(*args, **kw)
        z = np.asarray(z, dtype=np.float64).reshape(-1).copy()
        z[:3] = np.nan
        return w, h, rgb, z, seg
    monkeypatch.setattr(pb, "getCameraImage", glitch)
    depth = env.depth_image().ravel()
    assert np.all(np.isfinite(depth)) and np.all(depth[:3] == 1.0)
    assert np.array_equal(depth[3:], clean.ravel()[3:])
    env.close()
