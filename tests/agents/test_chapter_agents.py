"""Each chapter states its agent as a preset with named overrides: it changes exactly the fields it names, so a
change to a preset reaches the chapters that start from it instead of silently forking them."""

from dataclasses import replace

import pytest

from priorlib.agents.config import AgentConfig, config_changes
from priorlib.agents.nav_presets import preset


def test_config_changes_names_the_fields_that_differ():
    base = AgentConfig("td3", net_arch=(64, 64), batch_size=128)
    assert config_changes(base, replace(base, batch_size=256, tau=0.01)) == {"batch_size": 256, "tau": 0.01}
    assert config_changes(base, base) == {}


def _cases():
    from priorlib.experiments import ch04, ch05, ch09
    from priorlib.experiments.ch04_profile import PROFILES as P4
    from priorlib.experiments.ch05_profile import PROFILES as P5
    from priorlib.experiments.ch09_profile import PROFILES as P9

    for name, prof in P4.items():
        for cond in ("srl_fusion", "end_to_end"):
            c = ch04.CONDITION_SPECS[cond]
            yield f"ch04-{name}-{cond}", ch04.DQN_PRESET, ch04.dqn_overrides(prof, c), ch04.dqn_config(prof, c)
    for name, prof in P5.items():
        yield f"ch05-{name}", ch05.ddpg_preset(prof), ch05.ddpg_overrides(prof), ch05.ddpg_config(prof)
    for name, prof in P9.items():
        yield f"ch09-{name}", ch09.agent_preset(prof), ch09.agent_overrides(prof), ch09.agent_config(prof)


@pytest.mark.parametrize("case", list(_cases()), ids=lambda c: c[0])
def test_a_chapters_agent_is_its_preset_with_exactly_the_overrides_it_names(case):
    _, name, overrides, cfg = case
    changed = config_changes(preset(name).agent, cfg)
    assert set(changed) <= set(overrides)              # nothing changed that is not named
    assert all(getattr(cfg, k) == v for k, v in overrides.items())
