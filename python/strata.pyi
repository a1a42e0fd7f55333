# Type stubs of the Python module strata (python/src/*.cpp). See docs/python.md.
import os
from typing import Any, Callable, Iterable, Iterator, Mapping, Optional, Sequence, Tuple, Union

import numpy

__version__: str

_Path = Union[str, os.PathLike]
_Atoms = Union[Mapping[str, float], Iterable[Tuple[str, float]]]

class Error(Exception):
    file: Optional[str]
    line: Optional[int]
    column: Optional[int]

class ParseError(Error):
    reason: str
    source_line: str

class LimitExceeded(Error):
    limit: str  # "time", "steps", "depth", "memory" or "nodes"
    value: int

class PrologError(Error):
    ball: str

class IoError(Error): ...

class HaltRequest(Error):
    code: int

class ProbLogError(Error): ...
class PlanError(Error): ...

class PerceptionError(Error):
    path: str

class WorldError(Error):
    path: str

class TaskError(Error): ...
class BiasError(Error): ...

def default_data_dir() -> str: ...

class Term:
    name: str
    args: tuple[Any, ...]
    def __init__(self, name: str, args: Iterable[Any]) -> None: ...

class Var:
    name: str

class Query:
    goal: str
    is_open: bool
    def __iter__(self) -> Iterator[dict[str, Any]]: ...
    def __next__(self) -> dict[str, Any]: ...
    def close(self) -> None: ...
    def __enter__(self) -> Query: ...
    def __exit__(self, *args: Any) -> None: ...

class Engine:
    def __init__(self, *, max_depth: Optional[int] = None, max_steps: Optional[int] = None, timeout: float = 0.0,
                 max_memory_mb: Optional[int] = None, unknown_fails: bool = False) -> None: ...
    def consult_file(self, path: _Path) -> None: ...
    def consult_string(self, text: str, name: str = "<string>") -> None: ...
    def query(self, goal: str, *, terms: bool = False, max_depth: Optional[int] = None, max_steps: Optional[int] = None,
              timeout: Optional[float] = None, max_memory_mb: Optional[int] = None) -> Query: ...
    def prove(self, goal: str) -> bool: ...
    def answers(self, goal: str, max_answers: Optional[int] = None) -> list[str]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def limits(self) -> dict[str, Union[int, float]]: ...
    @property
    def stats(self) -> dict[str, int]: ...

class ProbLog:
    def __init__(self, text: str, name: str = "<string>", *, max_steps: Optional[int] = None,
                 max_depth: Optional[int] = None, timeout: Optional[float] = None,
                 max_memory_mb: Optional[int] = None, bdd_node_limit: Optional[int] = None) -> None: ...
    @staticmethod
    def from_file(path: _Path, *, max_steps: Optional[int] = None, max_depth: Optional[int] = None,
                  timeout: Optional[float] = None, max_memory_mb: Optional[int] = None,
                  bdd_node_limit: Optional[int] = None) -> ProbLog: ...
    def add_evidence(self, atom: str, value: bool = True) -> None: ...
    def add_weighted(self, atoms: _Atoms, groups: Optional[Iterable[Mapping[str, Any]]] = None) -> None: ...
    def probabilities(self) -> dict[str, float]: ...
    def log_probabilities(self) -> dict[str, float]: ...
    def set_probability(self, atom: str, p: float) -> None: ...
    def gradient(self, query: Union[int, str] = 0) -> list[dict[str, Any]]: ...
    def mpe(self) -> dict[str, Any]: ...
    def explain(self, query: str, k: int = 3) -> list[dict[str, Any]]: ...
    def sample(self, *, samples: int = 10000, seed: int = 0, timeout: float = 0.0) -> dict[str, Tuple[float, float, float]]: ...
    def ground(self) -> str: ...
    def circuit_dot(self) -> str: ...

class Task:
    def __init__(self, background: str, bias: str, examples: str) -> None: ...
    @staticmethod
    def from_dir(path: _Path, strict: bool = False) -> Task: ...
    head: str
    body: list[str]
    positives: int
    negatives: int
    warnings: list[str]

class LearnResult:
    found: bool
    partial: bool
    complete_search: bool
    optimal: bool
    limit: str
    program: list[str]
    size: int
    train: dict[str, int]
    weighted_fn: float
    weighted_fp: float
    score: float
    stats: dict[str, Any]
    warnings: list[str]

def learn(task: Union[Task, _Path], *, timeout: float = 0.0, noisy: bool = False, max_tested: int = 0,
          max_steps: int = 20000, max_depth: int = 2000, max_memory_mb: int = 4096,
          max_inventions: int = 20000) -> LearnResult: ...

class Perceived:
    detections: list[dict[str, Any]]
    sites: list[dict[str, Any]]
    atoms: dict[str, float]
    groups: list[dict[str, Any]]
    def to_problog(self) -> str: ...
    def to_json(self) -> str: ...

class Perceiver:
    def __init__(self, data_dir: Optional[_Path] = None, calibration: Optional[_Path] = None, *,
                 population: str = "spares", task: Optional[_Path] = None) -> None: ...
    def perceive(self, image: numpy.ndarray) -> Perceived: ...
    def perceive_detections(self, detections: Iterable[Mapping[str, Any]],
                            image: Optional[numpy.ndarray] = None) -> Perceived: ...
    camera_size: Tuple[int, int]

class Plan:
    probability: float
    towers: list[dict[str, Any]]  # {"site": str, "blocks": list[str]}
    actions: list[str]
    explanation: list[dict[str, Any]]
    def to_json(self) -> str: ...

class PlanResult:
    best: Optional[Plan]
    alternatives: list[Plan]
    reason: str
    exact: bool
    avoided: list[dict[str, Any]]
    stages: dict[str, dict[str, float]]
    stats: dict[str, Any]
    def to_json(self) -> str: ...

def batch(images: Union[_Path, Iterable[_Path]], rules: _Path, *, jobs: Optional[int] = None,
          perceiver: Optional[Perceiver] = None, bk: Union[None, bool, _Path] = None,
          objective: Union[None, bool, _Path] = None, data_dir: Optional[_Path] = None,
          calibration: Optional[_Path] = None, heights: Optional[Sequence[int]] = None, k: int = 1,
          min_prob: Optional[float] = None, timeout: Optional[float] = None) -> list[dict[str, Any]]: ...

def robustness(knobs: Sequence[str], *, levels: Sequence[float] = [0, 1, 2, 3], scenes: int = 20, spares: int = 0,
               seed: int = 1, mode: str = "catalogue", rules: Optional[Union[_Path, str]] = None,
               heights: Sequence[int] = [2, 3, 4], data_dir: Optional[_Path] = None,
               calibration: Optional[_Path] = None, jobs: int = 1,
               progress: Optional[Callable[[int, int], None]] = None) -> dict[str, Any]: ...

class Session:
    def __init__(self, rules: _Path, *, bk: Union[None, bool, _Path] = None, objective: Union[None, bool, _Path] = None,
                 data_dir: Optional[_Path] = None, heights: Optional[Sequence[int]] = None, k: Optional[int] = None,
                 min_prob: Optional[float] = None, explain_atoms: Optional[int] = None, timeout: Optional[float] = None,
                 max_expansions: Optional[int] = None, max_candidates: Optional[int] = None,
                 max_steps: Optional[int] = None, max_memory_mb: Optional[int] = None,
                 grounding: Optional[str] = None, task: Optional[_Path] = None) -> None: ...
    def plan(self, atoms: Union[Perceived, str, _Atoms], groups: Optional[Iterable[Mapping[str, Any]]] = None, *,
             heights: Optional[Sequence[int]] = None, k: Optional[int] = None, min_prob: Optional[float] = None,
             explain_atoms: Optional[int] = None, timeout: Optional[float] = None,
             max_expansions: Optional[int] = None) -> PlanResult: ...
    @property
    def options(self) -> dict[str, Any]: ...
