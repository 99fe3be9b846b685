"""The many-robot engine: placement, determinism whatever the thread count, performance numbers."""

from __future__ import annotations

import itertools
import json
import math

import pytest
import utilitor


def test_same_seed_same_timeline_on_1_2_and_8_threads(tmp_path):
    texts = []
    for threads in (1, 2, 8):
        run = utilitor.run("wander", robots=30, duration=5, threads=threads)
        texts.append(run.write_timeline(tmp_path / f"t{threads}.csv").read_bytes())
        assert run.performance["threads"] == threads and run.performance["robots"] == 30
    assert texts[0] == texts[1] == texts[2]


def test_random_free_placement_overlaps_nothing():
    run = utilitor.run("wander", robots=60, duration=0.05)
    world = run.scenario.world
    starts = [(r["x"][0], r["y"][0]) for r in run.robots]
    radius = 0.09  # hobby-2wd, com_offset 0: G = B
    assert all(world.is_free(x, y, radius) for x, y in starts)
    for (x1, y1), (x2, y2) in itertools.combinations(starts, 2):
        assert math.hypot(x1 - x2, y1 - y2) >= 2 * radius
    again = utilitor.run("wander", robots=60, duration=0.05)
    assert [(r["x"][0], r["y"][0]) for r in again.robots] == starts
    other = utilitor.run("wander", robots=60, duration=0.05, seed=9)
    assert [(r["x"][0], r["y"][0]) for r in other.robots] != starts


def test_run_robots_from_the_command_line(cli, tmp_path):
    r = cli(
        "run",
        "wander",
        "--robots",
        "12",
        "--duration",
        "2",
        "--record",
        "none",
        "--threads",
        "2",
        "--out",
        tmp_path / "o",
    )
    assert r.code == 0, r.err
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert len(s["robots"]) == 12 and not (tmp_path / "o" / "timeline.csv").exists()
    perf = s["performance"]
    assert set(perf) == {"robot_steps_per_s", "step_s", "wall_s", "threads", "steps", "robots"}
    assert perf["robots"] == 12 and perf["steps"] == 41 and perf["threads"] == 2
    assert "robot-steps/s" in r.out


def test_many_robots_need_random_placement(tmp_path):
    text = utilitor.scenario_text("wander").replace(
        "    pose: [-1.6, -0.5, 0.0]\n", "    pose: [-1.6, -0.5, 0.0]\n    count: 5\n"
    )
    (tmp_path / "s.yaml").write_text(text)
    with pytest.raises(utilitor.LoadError, match=r"robots\[0\]\.count: 5 robots at one pose would overlap"):
        utilitor.Scenario.load(tmp_path / "s.yaml")
    crowded = text.replace("count: 5", "count: 5000\n    placement: random_free")
    (tmp_path / "s.yaml").write_text(crowded)
    with pytest.raises(utilitor.RunError, match="no free place for robot"):
        utilitor.run(tmp_path / "s.yaml", duration=0.1)
