"""The package gives what the command line gives: the same summaries, the same field."""

import json
import subprocess

import numpy as np
import pytest

import panelnav


def cli_json(cli, *args):
    out = subprocess.run([cli, *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


@pytest.mark.parametrize(
    "name,planner,seed",
    [("paper-fig4", "flow", None), ("u-trap", "flow", None), ("u-trap", "apf", None), ("corridor", "flow", 3)],
)
def test_summary_matches_the_cli(cli, tmp_path, name, planner, seed):
    scenario = panelnav.Scenario.preset(name)
    if seed is not None:
        scenario = scenario.with_seed(seed)
    path = tmp_path / "scene.json"
    path.write_text(scenario.to_json())
    expected = cli_json(cli, "sim", str(path), "--json", "--planner", planner)
    got = panelnav.simulate(scenario, planner=planner).summary
    # Every key, bit for bit: the summary holds no wall-clock figure.
    assert got == expected


def test_trajectories_are_the_runs_poses():
    result = panelnav.simulate("paper-fig4")
    steps, robots, cols = result.trajectories.shape
    assert cols == 3 and robots == panelnav.Scenario.preset("paper-fig4").robots
    assert steps == result.summary["steps"] == len(result.times) == len(result.clearance)
    assert np.all(np.diff(result.times) > 0)
    # The leader ends within the goal radius of the target (the run reached it).
    target = np.array(panelnav.Scenario.preset("paper-fig4").to_dict()["target"])
    assert result.status == "reached"
    assert np.linalg.norm(result.trajectories[-1, 0, :2] - target) < 0.06
    # Each step moves a robot at most its top speed times dt.
    d = panelnav.Scenario.preset("paper-fig4").to_dict()
    step = np.linalg.norm(np.diff(result.trajectories[:, :, :2], axis=0), axis=2)
    assert step.max() <= d["control"]["max_speed"] * d["sim"]["dt"] * (1 + 1e-9)
    assert result.distances.shape == (steps, len(result.pairs))


def test_field_matches_the_cli(cli):
    xs = np.array([0.3, 1.0, 2.2])
    ys = np.array([0.3, 1.5, 2.0])
    args = ["field", "paper-fig4", "--json"]
    for x, y in zip(xs, ys):
        args += ["--at", f"{x},{y}"]
    expected = cli_json(cli, *args)
    u, v, psi = panelnav.field("paper-fig4", xs, ys)
    for k, row in enumerate(expected):
        assert u[k] == pytest.approx(row["u"], rel=1e-12, abs=1e-15)
        assert v[k] == pytest.approx(row["v"], rel=1e-12, abs=1e-15)
        assert psi[k] == pytest.approx(row["psi"], rel=1e-12, abs=1e-15)


def test_field_keeps_the_grid_shape():
    gx, gy = np.meshgrid(np.linspace(0.2, 2.5, 7), np.linspace(0.2, 2.5, 5))
    u, v, psi = panelnav.field("paper-fig4", gx, gy)
    assert u.shape == v.shape == psi.shape == (5, 7)
    f = panelnav.flow("paper-fig4")
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    np.testing.assert_array_equal(f.velocity(pts)[:, 0], u.ravel())
    np.testing.assert_array_equal(f.stream_function(pts), psi.ravel())


def test_the_flow_at_a_time_is_what_the_leader_has_seen():
    # At the start the leader has seen little; the known-map flow has every obstacle.
    early = panelnav.flow("paper-fig4", time=0.0)
    known = panelnav.flow("paper-fig4")
    later = panelnav.flow("paper-fig4", time=20.0)
    assert known.bodies >= later.bodies >= early.bodies
    assert later.panels > early.panels
