# Type stubs of the Rust extension module (python/src/lib.rs). The public API
# is in stlc/__init__.py; these are its building blocks.

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Kappa = Union[None, str, Sequence[float]]

class StlError(Exception):
    """An stlc diagnostic: the first error's fields, the rendering, and all of them."""

    code: str
    message: str
    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    help: Optional[str]
    rendered: str
    diagnostics: List[dict]

class Program:
    @staticmethod
    def parse(text: Union[str, bytes], name: str = "<string>") -> "Program": ...
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    def models(self) -> List[str]: ...
    def specs(self) -> List[str]: ...
    def model_of(self, spec: Optional[str] = None) -> Tuple[str, List[str], List[Tuple[str, float, float]], Optional[float]]: ...
    def summary(self, spec: Optional[str] = None) -> str: ...
    def split(self, spec: Optional[str] = None, kappa: Kappa = None, tau: Optional[Sequence[float]] = None, form: str = "complete", emit: str = "json") -> str: ...
    def milp(
        self,
        spec: Optional[str] = None,
        format: str = "lp",
        segment: Optional[int] = None,
        start: Optional[Sequence[float]] = None,
        objective: str = "effort",
        weight: float = 1.0,
        kappa: Kappa = None,
        tau: Optional[Sequence[float]] = None,
    ) -> str: ...
    def artifacts(
        self, spec: Optional[str] = None, objective: str = "effort", weight: float = 1.0, kappa: Kappa = None, tau: Optional[Sequence[float]] = None
    ) -> Tuple[List[Tuple[str, str, str]], List[str]]: ...
    def monitor_columns(
        self,
        columns: Sequence[npt.NDArray[np.float64]],
        names: Sequence[str],
        spec: Optional[str] = None,
        time: Optional[npt.NDArray[np.float64]] = None,
        clock: str = "seconds",
        dt: Optional[float] = None,
        resample: str = "hold",
        max_gap: float = 10.0,
        tail: str = "undecided",
        kappa: Kappa = None,
        tau: Optional[Sequence[float]] = None,
        log: str = "<data>",
        time_name: Optional[str] = None,
    ) -> Tuple[str, npt.NDArray[np.float64], npt.NDArray[np.int8], str]: ...
    def monitor_arrow(
        self,
        data: Any,
        fields: Sequence[str],
        spec: Optional[str] = None,
        time: Optional[str] = None,
        dt: Optional[float] = None,
        resample: str = "hold",
        max_gap: float = 10.0,
        tail: str = "undecided",
        kappa: Kappa = None,
        tau: Optional[Sequence[float]] = None,
        log: str = "<data>",
    ) -> Tuple[str, npt.NDArray[np.float64], npt.NDArray[np.int8], str]: ...
    def monitor_file(
        self,
        path: str,
        spec: Optional[str] = None,
        map: Optional[str] = None,
        time: Optional[str] = None,
        dt: Optional[float] = None,
        resample: str = "hold",
        max_gap: float = 10.0,
        tail: str = "undecided",
        kappa: Kappa = None,
        tau: Optional[Sequence[float]] = None,
        format: Optional[str] = None,
        time_source: str = "log",
        msg_path: Sequence[str] = ...,
        ros_distro: Optional[str] = None,
    ) -> Tuple[str, npt.NDArray[np.float64], npt.NDArray[np.int8], str]: ...
    def online(self, spec: Optional[str] = None, kappa: Kappa = None, tau: Optional[Sequence[float]] = None) -> "Online": ...
    def synthesize(
        self,
        spec: Optional[str] = None,
        mode: str = "modular",
        solver: Optional[str] = None,
        objective: str = "effort",
        weight: float = 1.0,
        time_limit: float = 60.0,
        kappa: Kappa = None,
        tau: Optional[Sequence[float]] = None,
        warm_start: bool = False,
    ) -> Tuple[str, str, Optional[float], Optional[float], Optional[npt.NDArray[np.float64]], Optional[npt.NDArray[np.float64]], str]: ...

class Online:
    @property
    def states(self) -> List[str]: ...
    def push(self, values: Sequence[float]) -> List[Tuple[int, float, bool]]: ...
    def push_columns(self, columns: Sequence[npt.NDArray[np.float64]]) -> Tuple[npt.NDArray[np.uint64], npt.NDArray[np.float64], npt.NDArray[np.bool_]]: ...
    def finish(self) -> str: ...

def error_codes() -> List[Tuple[str, str, str]]: ...
def has_highs() -> bool: ...
def choices() -> Dict[str, List[str]]: ...
def fleet_columns() -> List[str]: ...
def inspect(path: str, msg_path: Sequence[str] = ..., ros_distro: Optional[str] = None) -> str: ...
def make_error(code: str, message: str, help: Optional[str] = None) -> StlError: ...
