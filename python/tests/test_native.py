"""The native API: World, settle and patterns, the experiments' dicts against the CLI's --json."""

from __future__ import annotations

import json

import numpy as np
import pytest

import spark_rover
from conftest import without_timings

SHORT_SPARK = dict(max_targets=20, test_every=1000, max_actions=2000)
SHORT_SPARK_ARGS = ["--max-targets", "20", "--test-every", "1000", "--max-actions", "2000"]


def test_world_steps_like_the_library():
    w = spark_rover.World("arenas/spark-learning.ron", seed=4)
    obs = w.observation()
    assert obs["tick"] == 0 and len(obs["distance"]) == 3
    assert w.pose() == pytest.approx((40.0, 40.0, 0.785))
    assert w.clamp_command(10.0, 99.0) == pytest.approx((np.pi, 10.0))
    assert w.clamp_command(float("nan"), 3.0) == (0.0, 3.0)
    out = w.step(0.0, 10.0)
    assert out["in_contact"] is False and out["target_reached"] is None
    assert w.tick == 1 and w.observation()["tick"] == 1
    x, y, _ = w.pose()
    assert (x - 40.0) ** 2 + (y - 40.0) ** 2 == pytest.approx(100.0, rel=1e-3)
    assert w.spark_inputs().dtype == np.float32
    assert w.targets()[0]["number"] == 1
    assert w.render().shape == (340, 340, 3)


def test_world_params_and_errors():
    w = spark_rover.World("arenas/spark-learning.ron", params={"contact": "slide"})
    assert w.params()["contact"] == "slide"
    with pytest.raises(ValueError, match="unknown key"):
        spark_rover.World("arenas/spark-learning.ron", params={"nope": 1})
    with pytest.raises(ValueError):
        spark_rover.World("arenas/spark-learning.ron", params={"dt_s": -1.0})
    with pytest.raises(ValueError, match="cannot read arena"):
        spark_rover.World("missing.ron")
    with pytest.raises(ValueError, match="1:"):
        spark_rover.World(__file__)  # not RON


def test_settle_and_patterns():
    s = spark_rover.settle([1, 0, 0, -1] + [0] * 12)
    assert s["saturated"] and s["converged"]
    assert len(s["y1"]) == 16
    assert spark_rover.pattern_code(s["y1"]) == s["code"]
    assert spark_rover.pattern_code([1.0] + [-1.0] * 15) == 1
    x1 = spark_rover.spark_cell_map([0.1, 0.2, 0.3, 0.4])
    assert (x1[0], x1[12], x1[3], x1[6], x1[9]) == (0.1, 0.2, 0.3, 0.4, 0.4)
    with pytest.raises(ValueError):
        spark_rover.settle([0.0] * 5)
    with pytest.raises(ValueError):
        spark_rover.settle([0.0] * 16, gamma=float("nan"))
    with pytest.raises(ValueError):
        spark_rover.pattern_code([1.0] * 5)


def test_experiment_spark_is_the_cli_json(cli):
    ours = spark_rover.experiment_spark(seed=1, **SHORT_SPARK)
    theirs = json.loads(cli("experiment", "spark", "--seed", "1", *SHORT_SPARK_ARGS, "--json"))
    assert set(ours) == set(theirs)
    assert without_timings(ours) == without_timings(theirs)


def test_experiment_representation_is_the_cli_json(cli):
    opts = dict(seed=2, cycles=10, test_cycles=3, basin_res=11)
    ours = spark_rover.experiment_representation(**opts)
    theirs = json.loads(cli("experiment", "representation", "--seed", "2", "--cycles", "10",
                            "--test-cycles", "3", "--basin-res", "11", "--json"))
    assert set(ours) == set(theirs)
    assert without_timings(ours) == without_timings(theirs)


def test_experiment_errors_are_value_errors():
    with pytest.raises(ValueError, match="no-such-option"):
        spark_rover.experiment_spark(no_such_option=3)
    with pytest.raises(ValueError):
        spark_rover.experiment_spark(seeds=0)
    with pytest.raises(ValueError, match="arena"):
        spark_rover.experiment_spark(seed=1, learning_arena="missing.ron", **SHORT_SPARK)
    with pytest.raises(ValueError):
        spark_rover.experiment_representation(print_params=True)


def test_run_episode_is_the_cli_run(cli):
    ours = spark_rover.run_episode("arenas/spark-testing.ron", "random", seed=3, targets=3)
    theirs = json.loads(cli("run", "--arena", "arenas/spark-testing.ron", "--controller",
                            "random", "--seed", "3", "--targets", "3", "--json"))
    for key in ("ticks", "targets_found", "collisions", "actions_per_target",
                "collisions_per_target"):
        assert ours[key] == theirs[key], key
    assert len(ours["per_target"]) == 3
    with pytest.raises(ValueError, match="unknown controller"):
        spark_rover.run_episode("arenas/spark-testing.ron", "nope")
    with pytest.raises(ValueError):
        spark_rover.run_episode("arenas/spark-testing.ron", ticks=0)
