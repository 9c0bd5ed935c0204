"""Type stubs of the panelnav package."""

from dataclasses import dataclass
from os import PathLike
from typing import Any, Iterable, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._core import Flow as Flow, PanelSystem as PanelSystem, Scenario as Scenario

__version__: str

ScenarioLike = Union[Scenario, str, PathLike[str], dict]

@dataclass(frozen=True)
class SimulationResult:
    summary: dict
    status: str
    trajectories: npt.NDArray[np.float64]
    times: npt.NDArray[np.float64]
    distances: npt.NDArray[np.float64]
    clearance: npt.NDArray[np.float64]
    pairs: List[Tuple[int, int, float]]

def simulate(scenario: ScenarioLike, planner: str = "flow", seed: Optional[int] = None) -> SimulationResult: ...
def sweep(
    scenarios: Iterable[ScenarioLike],
    planner: str = "flow",
    processes: Optional[int] = None,
    progress: bool = False,
) -> List[dict]: ...
def flow(scenario: ScenarioLike, time: Optional[float] = None, planner: str = "flow") -> Flow: ...
def field(
    scenario: ScenarioLike, x: npt.ArrayLike, y: npt.ArrayLike, time: Optional[float] = None, planner: str = "flow"
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
