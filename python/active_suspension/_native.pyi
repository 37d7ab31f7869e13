"""Type stubs of the native module (python/src/lib.rs). The public API is in __init__.py."""

from typing import Callable, List, Optional, Sequence, Tuple

VERSION: str

class ActiveSuspensionError(Exception): ...
class ScenarioError(ActiveSuspensionError): ...
class FmuError(ActiveSuspensionError): ...
class SimulationError(ActiveSuspensionError): ...

# (dtype "f8" | "i4" | "?" | "str", little-endian bytes or None, strings or None)
Column = Tuple[str, Optional[bytes], Optional[List[str]]]
# (label, column names, columns, log lines, termination message)
RunData = Tuple[str, List[str], List[Column], List[str], Optional[str]]

def run(
    source: str,
    format: str,
    name: str,
    set: Sequence[str],
    duration: Optional[float] = None,
    step: Optional[float] = None,
    algorithm: Optional[str] = None,
) -> Tuple[str, List[RunData], List[Tuple[str, str]]]: ...
def sweep_base(
    source: str,
    format: str,
    name: str,
    classes: Sequence[str],
    speeds: Sequence[float],
    thetas: Sequence[float],
    duration: Optional[float] = None,
    strict: bool = False,
) -> str: ...
def sweep_threads(
    base: str,
    classes: Sequence[str],
    speeds: Sequence[float],
    thetas: Sequence[float],
    threads: int,
    progress: Optional[Callable[[], object]] = None,
) -> Tuple[str, float, int]: ...
def sweep_point(
    base: str, class_: str, speed: float, theta: Optional[float] = None
) -> bytes: ...
class SweepFmus:
    def __init__(self, base: str) -> None: ...
    @property
    def loaded(self) -> bool: ...
    @property
    def runs(self) -> int: ...
    def point(
        self, base: str, class_: str, speed: float, theta: Optional[float] = None
    ) -> bytes: ...

def sweep_failed(message: str) -> bytes: ...
def sweep_table(
    classes: Sequence[str],
    speeds: Sequence[float],
    thetas: Sequence[float],
    passive: Sequence[bytes],
    active: Sequence[bytes],
) -> str: ...
def scenarios() -> List[str]: ...
def fmu_dir() -> str: ...
