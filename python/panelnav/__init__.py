"""panelnav: potential-flow navigation of a robot formation with a real-time panel method.

The Rust core of the ``panelnav`` command line, as a Python package::

    import panelnav
    result = panelnav.simulate(panelnav.Scenario.preset("u-trap"))
    result.status                    # "reached"
    result.summary["time_s"]         # the keys of `panelnav sim --json`
    result.trajectories.shape        # (steps, robots, 3): x, y, heading

- :class:`Scenario`: a validated scenario (``preset``, ``load``, ``from_dict``, ``to_dict``).
- :func:`simulate`: one run, with its summary (the keys of ``panelnav sim --json``) and arrays.
- :func:`sweep`: many runs on every core, the interpreter released while they run.
- :func:`field` and :func:`flow`: the planning flow, evaluated on numpy points.
- :class:`PanelSystem`: the panel method alone, on your own polygons and discs.

A run is a pure function of its scenario and seed: the same inputs give the same numbers
here, in the command line and in the browser demo.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field as _field
from typing import Any, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from ._core import Flow, PanelSystem, Scenario, __version__
from . import _core

__all__ = [
    "Scenario",
    "Flow",
    "PanelSystem",
    "SimulationResult",
    "simulate",
    "sweep",
    "field",
    "flow",
    "__version__",
]


@dataclass(frozen=True)
class SimulationResult:
    """One simulation's outcome.

    Attributes:
        summary: the run's summary, a dict with the keys of ``panelnav sim --json``.
        status: how the run ended: ``"reached"`` (the whole formation), ``"stalled"`` (the
            leader), ``"followers-late"`` or ``"timeout"``.
        trajectories: (steps, robots, 3) array of each robot's x (m), y (m) and heading (rad)
            after each step, the leader first.
        times: (steps,) array of the simulated time (s) after each step.
        distances: (steps, pairs) array of the formation's inter-robot distances (m), one
            column per pair of ``pairs``.
        clearance: (steps,) array of the least robot-obstacle clearance (m) after each step.
        pairs: the formation's pairs as (i, j, desired distance in m), the columns of
            ``distances``.
    """

    summary: dict
    status: str
    trajectories: np.ndarray
    times: np.ndarray
    distances: np.ndarray
    clearance: np.ndarray
    pairs: List[Tuple[int, int, float]] = _field(default_factory=list)


def _scenario(scenario: Any) -> Scenario:
    """A :class:`Scenario` from a Scenario, a preset name or path, or a dict."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, dict):
        return Scenario.from_dict(scenario)
    if isinstance(scenario, str) or hasattr(scenario, "__fspath__"):
        return Scenario.load(scenario)
    raise TypeError(
        f"scenario: expected a panelnav.Scenario, a preset name, a path or a dict, "
        f"got {type(scenario).__name__}"
    )


def simulate(scenario: Any, planner: str = "flow", seed: Optional[int] = None) -> SimulationResult:
    """Run ``scenario`` to its end (arrival, stall or ``sim.max_time``).

    Args:
        scenario: a :class:`Scenario`, a preset name, a scenario file's path or a dict.
        planner: ``"flow"`` (the panel method) or ``"apf"`` (the classic potential field).
        seed: the sensor-noise seed; ``None`` keeps the scenario's ``sim.seed``.

    Returns:
        A :class:`SimulationResult` with the summary and the per-step arrays.

    Raises:
        ValueError: the scenario or an argument is invalid (the message names it).
        RuntimeError: the simulation failed (an ill-conditioned panel system, say).
    """
    summary, status, poses, times, distances, clearance, pairs = _core.simulate_arrays(
        _scenario(scenario), planner, seed
    )
    return SimulationResult(
        summary=json.loads(summary),
        status=status,
        trajectories=poses,
        times=times,
        distances=distances,
        clearance=clearance,
        pairs=[tuple(p) for p in pairs],
    )


def sweep(
    scenarios: Iterable[Any],
    planner: str = "flow",
    processes: Optional[int] = None,
    progress: bool = False,
) -> List[dict]:
    """Run many scenarios on ``processes`` threads (``None``: every core) and return their
    summaries, in order. The interpreter is released while they run, and each run is a pure
    function of its scenario and seed, so the result is that of :func:`simulate` one by one.

    Args:
        scenarios: Scenarios, preset names, paths or dicts.
        planner: ``"flow"`` or ``"apf"``.
        processes: the number of worker threads (at least 1); ``None`` for every core.
        progress: show a progress bar (``tqdm`` when installed, else a line on stderr).
    """
    scenes = [_scenario(s) for s in scenarios]
    if processes is not None and processes < 1:
        raise ValueError("processes: must be at least 1")
    if not progress:
        return [json.loads(s) for s in _core.sweep_summaries(scenes, planner, processes)]
    import os
    import sys

    workers = processes or os.cpu_count() or 1
    # Batches of a few runs per worker: the bar moves, the threads stay busy.
    batch = max(1, 4 * workers)
    try:
        from tqdm import tqdm

        bar = tqdm(total=len(scenes), desc=f"panelnav sweep ({planner})")
        tick, close = bar.update, bar.close
    except ImportError:
        done = [0]

        def tick(n: int) -> None:
            done[0] += n
            print(f"\rpanelnav sweep: {done[0]}/{len(scenes)}", end="", file=sys.stderr)

        def close() -> None:
            print(file=sys.stderr)

    out: List[dict] = []
    try:
        for k in range(0, len(scenes), batch):
            part = scenes[k : k + batch]
            out += [json.loads(s) for s in _core.sweep_summaries(part, planner, processes)]
            tick(len(part))
    finally:
        close()
    return out


def flow(scenario: Any, time: Optional[float] = None, planner: str = "flow") -> Flow:
    """The planning flow of ``scenario``.

    With ``time=None``: every obstacle known, from the first leader pose (what
    ``panelnav field`` evaluates). With a time (s): the flow the leader plans with after that
    much of the run with ``planner``, built from what its laser has seen.
    """
    return _core.planning_flow(_scenario(scenario), time, planner)


def _points(x: Any, y: Any) -> Tuple[np.ndarray, Tuple[int, ...]]:
    """x and y as an (n, 2) float array and their common shape."""
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    if xa.shape != ya.shape:
        raise ValueError(f"x and y: expected the same shape, got {xa.shape} and {ya.shape}")
    bad = ~(np.isfinite(xa) & np.isfinite(ya))
    if bad.any():
        first = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(f"x, y: not finite at index {first}")
    return np.ascontiguousarray(np.stack([xa.ravel(), ya.ravel()], axis=1)), xa.shape


def field(
    scenario: Any, x: Any, y: Any, time: Optional[float] = None, planner: str = "flow"
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Velocity (u, v in m/s) and stream function (psi in m^2/s) of the planning flow at the
    points (x, y), arrays of any one shape (``np.meshgrid`` output, say); returns three
    arrays of that shape. ``time`` and ``planner`` as in :func:`flow`.
    """
    pts, shape = _points(x, y)
    u, v, psi = flow(scenario, time, planner).evaluate(pts)
    return u.reshape(shape), v.reshape(shape), psi.reshape(shape)
