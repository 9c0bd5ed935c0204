"""The panel method alone through PanelSystem, against the exact flows."""

import numpy as np
import pytest

import panelnav


def ring(radius, n, center=(0.0, 0.0)):
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.stack([center[0] + radius * np.cos(t), center[1] + radius * np.sin(t)], axis=1)


def cylinder_exact(points, radius, speed, circulation):
    x, y = points[:, 0], points[:, 1]
    r2 = x * x + y * y
    theta = np.arctan2(y, x)
    # Uniform flow past a cylinder with circulation (counter-clockwise positive).
    ur = speed * (1 - radius**2 / r2) * np.cos(theta)
    ut = -speed * (1 + radius**2 / r2) * np.sin(theta) + circulation / (2 * np.pi * np.sqrt(r2))
    u = ur * np.cos(theta) - ut * np.sin(theta)
    v = ur * np.sin(theta) + ut * np.cos(theta)
    return np.stack([u, v], axis=1)


@pytest.mark.parametrize("circulation", [0.0, 1.5])
def test_cylinder_against_the_exact_flow(circulation):
    radius = 0.5
    system = panelnav.PanelSystem(
        [{"center": (0.0, 0.0), "radius": radius}],
        freestream=(1.0, 0.0),
        circulations=[circulation],
        panel_length=0.02,
    )
    system.solve()
    assert system.residual() < 1e-10
    points = ring(1.1 * radius, 90)
    err = np.abs(system.velocity(points) - cylinder_exact(points, radius, 1.0, circulation)).max()
    # Second order: about 1e-3 of U at 157 panels, 1.1 radii out.
    assert err < 5e-3, err
    assert system.strengths.shape == (system.panel_count,)


def test_the_error_falls_with_the_panel_count():
    points = ring(0.55, 60)
    exact = cylinder_exact(points, 0.5, 1.0, 0.0)
    errors = []
    for length in (0.1, 0.05, 0.025):
        s = panelnav.PanelSystem([{"center": (0.0, 0.0), "radius": 0.5}], panel_length=length)
        s.solve()
        errors.append(np.abs(s.velocity(points) - exact).max())
    assert errors[0] > 2.5 * errors[1] > 2.5 * 2.5 * errors[2] / 2.5


def test_no_flow_through_a_polygon():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    system = panelnav.PanelSystem([square], method="linear-vortex", sink=(3.0, 0.5, 1.0))
    flow = system.solve()
    # Just outside the right wall, away from the corners, the flow runs along the wall.
    ys = np.linspace(0.2, 0.8, 7)
    pts = np.stack([np.full_like(ys, 1.0 + 1e-3), ys], axis=1)
    vel = flow.velocity(pts)
    assert np.abs(vel[:, 0]).max() < 0.02 * np.abs(vel).max()
    assert flow.inside(np.array([[0.5, 0.5], [2.0, 2.0]])).tolist() == [True, False]


@pytest.mark.parametrize("method", ["linear-vortex", "source-vortex", "lumped-vortex"])
def test_every_method_solves(method):
    s = panelnav.PanelSystem([ring(0.3, 24, (1.0, 1.0))], method=method)
    s.solve()
    assert s.method == method
    assert np.isfinite(s.strengths).all()
    psi = s.stream_function(np.array([[3.0, 1.0]]))
    assert psi.shape == (1,) and np.isfinite(psi).all()
