"""The learning probes under ``benchmarks/`` still run against the package (a change to the training API broke
``ch04_learning.py`` once without any test noticing): each runs a few episodes and prints its JSON line."""

from __future__ import annotations

import json
import subprocess
import sys

from priorlib.paths import REPO_ROOT


def test_the_chapter_4_learning_probe_runs_and_reports():
    small = json.dumps({"n_envs": 2, "max_steps": 20, "srl_update_episodes": [2], "srl_epochs": 1,
                        "srl_memory": 500, "srl_batch": 32})
    out = subprocess.run([sys.executable, "benchmarks/ch04_learning.py", "srl_fusion", "4", "--set", small],
                         cwd=REPO_ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    line = json.loads(out.stdout.strip().splitlines()[-1])
    assert line["benchmark"] == "ch04_learning" and line["episodes"] >= 4
    assert line["srl_updates"] and line["srl_updates"][0][0] == 2        # the State-Net retrained at episode 2
