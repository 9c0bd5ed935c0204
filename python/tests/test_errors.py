"""Bad input raises a clear error, naming what is wrong and where."""

import numpy as np
import pytest

import panelnav


def test_a_bad_scenario_names_the_json_path():
    d = panelnav.Scenario.preset("paper-fig4").to_dict()
    d["obstacles"][0] = {"polygon": [[0, 0], [1]]}
    with pytest.raises(ValueError, match=r"obstacles\[0\]\.polygon\[1\]"):
        panelnav.Scenario.from_dict(d)


def test_an_unknown_key_is_refused():
    d = panelnav.Scenario.preset("paper-fig4").to_dict()
    d["sim"]["dtt"] = 0.1
    with pytest.raises(ValueError, match="sim"):
        panelnav.Scenario.from_dict(d)


def test_an_unknown_preset_and_a_missing_file():
    with pytest.raises(ValueError):
        panelnav.Scenario.preset("no-such-scene")
    with pytest.raises(OSError, match="neither a preset"):
        panelnav.Scenario.load("/nonexistent/scene.json")


def test_an_unknown_planner():
    with pytest.raises(ValueError, match="planner"):
        panelnav.simulate("paper-fig4", planner="rrt")


def test_a_wrong_array_shape():
    f = panelnav.flow("paper-fig4")
    with pytest.raises(ValueError, match=r"\(n, 2\)"):
        f.velocity(np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"\(n, 2\)"):
        f.velocity(np.zeros(4))
    with pytest.raises(ValueError, match="same shape"):
        panelnav.field("paper-fig4", np.zeros(3), np.zeros(4))


def test_nan_points():
    f = panelnav.flow("paper-fig4")
    with pytest.raises(ValueError, match=r"points\[1\]"):
        f.velocity(np.array([[0.5, 0.5], [np.nan, 1.0]]))
    with pytest.raises(ValueError, match="not finite"):
        panelnav.field("paper-fig4", [0.5, np.inf], [0.5, 0.5])


def test_bad_panel_systems():
    with pytest.raises(ValueError, match="at least one body"):
        panelnav.PanelSystem([])
    with pytest.raises(ValueError, match="method"):
        panelnav.PanelSystem([{"center": (0, 0), "radius": 1}], method="doublet")
    with pytest.raises(ValueError, match="circulations"):
        panelnav.PanelSystem([{"center": (0, 0), "radius": 1}], circulations=[1.0, 2.0])
    with pytest.raises(ValueError, match=r"bodies\[0\]"):
        panelnav.PanelSystem([np.array([[0.0, 0.0], [1.0, 0.0]])])
    with pytest.raises(RuntimeError, match="solve"):
        panelnav.PanelSystem([{"center": (0, 0), "radius": 1}]).strengths


def test_a_bad_time():
    with pytest.raises(ValueError, match="time"):
        panelnav.flow("paper-fig4", time=-1.0)
