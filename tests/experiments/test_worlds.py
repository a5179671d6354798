import dataclasses

import pytest

from priorlib.envs.maps import available_maps
from priorlib.experiments import worlds
from priorlib.report import ResultStore


def test_profiles_validate_their_fields():
    assert worlds.make_profile("smoke", seeds=[3], twin_steps=5).seeds == (3,)
    with pytest.raises(ValueError, match="twin_steps"):
        worlds.make_profile("smoke", twin_steps=0)
    with pytest.raises(ValueError, match="unknown profile 'huge'"):
        worlds.make_profile("huge")


def test_maps_are_recorded_and_tabulated(tmp_path):
    store = ResultStore("worlds", "smoke", root=tmp_path)
    maps = worlds.run_maps(store, worlds.PROFILES["smoke"])
    assert set(maps.units) == set(available_maps())
    assert maps.metrics("ch9_env2")["interior_area_m2"] == pytest.approx(68.5)
    table = worlds.maps_table(maps)
    assert all(name in table for name in maps.units) and "(reconstruction)" in table
    assert (tmp_path / "worlds" / "smoke" / "maps.json").exists()


def test_twin_drive_stays_close_to_the_2d_world_over_a_short_drive():
    metrics, curves = worlds.twin_drive(0, 20)
    assert metrics["steps_2d"] == metrics["steps_twin"] == 20
    assert metrics["final_gap_m"] < 0.05
    assert metrics["lidar_rmse_median_m"] < 0.01
    assert curves["path_2d"].shape == curves["path_twin"].shape == (21, 3)


def test_slam_drive_and_exploration_are_recorded_and_tabulated(tmp_path):
    from priorlib.experiments import worlds_slam

    store = ResultStore("worlds", "smoke", root=tmp_path)
    prof = dataclasses.replace(worlds.make_profile("smoke"), slam_maps=("square",), seeds=(0,), slam_steps=80, particles=4,
                               explore_maps=("square",), explore_starts=4, explore_steps=300)
    rec = worlds_slam.run_slam(store, prof)
    m = rec.metrics("square/seed0")
    assert m["updates"] > 0 and m["ate_rbpf_m"] > 0 and m["ate_ratio"] == m["ate_rbpf_m"] / m["ate_odometry_m"]
    assert rec.curve("square/seed0", "estimate").shape == (81, 3)
    assert "square/seed0" in worlds_slam.slam_table(rec)
    ex = worlds_slam.run_exploration(store, prof)
    assert list(ex.units) == ["square/start0"]          # square has one fixed start
    assert ex.metrics("square/start0")["outcome"] == "complete"
    assert "complete" in worlds_slam.exploration_table(ex)


def test_slam_profiles_validate_their_fields():
    with pytest.raises(ValueError, match="particles"):
        worlds.WorldsProfile("x", seeds=(0,), twin_steps=5, particles=0)
