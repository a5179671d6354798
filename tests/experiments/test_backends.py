"""The same seeds give the same results files on the local process pool and on Ray (a local Ray instance)."""

import json

import numpy as np
import pytest

from priorlib.experiments import ch03, worlds, worlds_slam
from priorlib.report import ResultStore

ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def ray_instance():
    if ray.is_initialized():
        ray.shutdown()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def _run_smoke(root, backend, monkeypatch):
    monkeypatch.setenv("PRIORLIB_BACKEND", backend)
    monkeypatch.setenv("PRIORLIB_WORKERS", "2")
    store = ResultStore("ch03", "smoke", root=root)
    prof = ch03.make_profile("smoke", seeds=[0, 1])
    ch03.run_reward_shaping(store, prof)        # tabular Q-learning and SB3 DQN units (ch03's SB3 classic control,
                                                # 4 algorithms more, ran here too: 40 s for no new kind of unit)
    wstore = ResultStore("worlds", "smoke", root=root)
    worlds_slam.run_slam(wstore, worlds.make_profile("smoke"))
    return sorted(root.glob("*/smoke/*.json"))


def _content(path):
    doc = json.loads(path.read_text())
    doc.pop("provenance")
    return json.dumps(doc)        # order-sensitive: the units are in the order given on both backends


def test_ray_and_local_give_identical_results(tmp_path, monkeypatch, ray_instance):
    local = _run_smoke(tmp_path / "local", "local", monkeypatch)
    on_ray = _run_smoke(tmp_path / "ray", "ray", monkeypatch)
    assert [p.name for p in local] == [p.name for p in on_ray] and len(local) >= 2
    for a, b in zip(local, on_ray):
        assert _content(a) == _content(b), a.name
        za, zb = a.with_suffix(".npz"), b.with_suffix(".npz")
        if za.exists():
            with np.load(za) as x, np.load(zb) as y:
                assert sorted(x.files) == sorted(y.files)
                assert all(np.array_equal(x[k], y[k]) for k in x.files), a.name
