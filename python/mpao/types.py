"""The shapes of mpao's results, for type checkers and editors: ``from mpao.types import PlanResult``.

Each is a ``TypedDict`` naming the keys of the dict a call returns (a test checks them against the
real results); arrays are numpy arrays, float64 unless said otherwise.
"""

from typing import Any, Optional, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

ArrayLike = Union[npt.ArrayLike, Sequence[float]]
"""What an array argument accepts: a numpy array, or anything ``numpy.asarray`` takes."""
F64 = npt.NDArray[np.float64]
"""A float64 numpy array."""


class IkResult(TypedDict):
    """``Robot.ik`` on one target (on ``(n, 4, 4)`` targets each field is an array of ``n``)."""

    q: Optional[F64]  # (dof,) rad; None (NaN rows in a batch) where not converged
    converged: bool
    position_error_m: float
    rotation_error_rad: float
    iterations: int
    restarts: int
    failure: Optional[str]  # "iteration_cap", "joint_limit", "singular", "non_finite_input", "unreachable"

class SeqikResult(TypedDict):
    """``seqik``: the decoded trajectory and the paper's metric of it."""

    success: bool
    trajectory: F64  # (states, dof) rad
    waypoints: int
    substeps: int
    densified_states: int
    max_translation_deviation_m: Optional[float]
    max_rotation_deviation_rad: Optional[float]
    goal_translation_error_m: Optional[float]
    goal_rotation_error_rad: Optional[float]
    failure: Any  # None, or {"stage": ..., ...}
    micros: float

class ObjectInfo(TypedDict):
    """One entry of ``World.objects``."""

    id: str
    scene: str
    split: str  # "train", "val" or "test"
    type: str  # "prismatic", "vertical_hinge", "down_hinge", "up_hinge", "sliding"
    category: str
    range: float  # m or rad
    waypoints: F64  # (10, 4, 4) in the scene frame

class ViewImages(TypedDict):
    """``World.render``: what one camera sees."""

    rgb: npt.NDArray[np.uint8]  # (H, W, 3), with the red target marker
    depth: npt.NDArray[np.float32]  # (H, W) m, 0 where nothing is seen
    ids: npt.NDArray[np.uint16]  # (H, W)
    intrinsics: F64  # (3, 3)
    scene_from_camera: F64  # (4, 4), x right, y down, z forward
    handle_pixel: F64  # (2,) u, v

class CheckResult(TypedDict):
    """``check``: ``mpao check --json``'s fields."""

    object: str
    feasible: bool
    base: list[float]  # x, y, height (m), yaw (rad)
    yaw: float  # base[3] again (kept one release)
    arm: list[float]
    failure: Any  # None, or {"stage": ..., ...}
    densified_states: int
    max_translation_deviation_m: Optional[float]
    max_rotation_deviation_rad: Optional[float]
    goal_translation_error_m: Optional[float]
    goal_rotation_error_rad: Optional[float]
    trajectory: F64  # (states, 7)
    substeps: int
    micros: float

class SearchResult(TypedDict):
    """``search``: the first feasible candidate of Θ, or None in each field."""

    object: str
    feasible: bool
    tries: int
    candidate_index: Optional[int]
    base: Optional[list[float]]  # x, y, height (m), yaw (rad)
    arm: Optional[list[float]]
    trajectory: Optional[F64]  # (states, 7)
    seconds: float

class QueryTimes(TypedDict):
    """A query's timings (s)."""

    rank: float
    observe: float
    decode: float
    total: float

class PlanCore(TypedDict):
    """What every plan says, with or without a world."""

    found: bool
    tries: int
    examined: int
    candidate_index: Optional[int]
    base: Optional[list[float]]  # x, y, height (m), yaw (rad)
    arm: Optional[list[float]]
    trajectory: F64  # (states, dof); (states, dof + 3), the base's move first, with base motion
    base_motion: str  # "fixed" or "holonomic"
    substeps: int
    base_support: bool
    seconds: QueryTimes

class PlanResult(PlanCore):
    """``Model.plan``: ``mpao plan --json``'s fields, the scores and the view it saw."""

    object: str
    view: int
    view_files: Optional[str]
    target_from_annotation: bool
    full_check_feasible: Optional[bool]
    full_check_failure: Any
    max_translation_deviation_m: Optional[float]
    max_rotation_deviation_rad: Optional[float]
    detection: Optional[dict[str, Any]]
    finger_opening_m: Optional[float]  # the widest free opening at the first state, up to the stroke
    scores: F64  # (40, 11, 16)
    view_images: ViewImages

class FramePlanResult(PlanCore):
    """``Model.plan_frame``: a plan from a camera frame alone, in the camera's floor frame."""

    object: str
    frame: str  # "camera floor frame"
    view_files: Optional[str]
    pixel: list[float]
    detection: dict[str, Any]

class LabelCounts(TypedDict):
    """``label``: objects labelled by this call, and in the shard."""

    labelled: int
    in_shard: int

class EpochMetrics(TypedDict):
    """One epoch of ``train``."""

    epoch: int
    train_loss: float
    val_loss: float
    val_average_precision: float
    val_success_at_1: float
    val_success_at_10: float
    val_any_feasible: float
    seconds: float

class EvalCurve(TypedDict):
    """``eval``: success vs tries of one method on one articulation type."""

    method: str
    articulation: str
    queries: int
    success_percent: list[float]  # within k tries, k = 1 … max_tries
    success_percent_examined: list[float]  # counting candidates ruled out before decoding
    median_seconds: float
    median_seconds_returned: Optional[float]
    median_rank_seconds: float

class EvalQuery(TypedDict):
    """``eval``: one method's query on one object."""

    object: str
    articulation: str
    method: str
    tries: Optional[int]
    examined: Optional[int]
    success: bool
    max_translation_deviation_m: Optional[float]
    max_rotation_deviation_rad: Optional[float]
    translation_deviation: Optional[float]  # deprecated: max_translation_deviation_m
    rotation_deviation: Optional[float]  # deprecated: max_rotation_deviation_rad
    seconds: float
    rank_seconds: float

class EvalFullSearch(TypedDict):
    """``eval``: whether any candidate of Θ is feasible for an object."""

    object: str
    articulation: str
    feasible: bool

class EvalResult(TypedDict):
    """``eval``: ``eval.json``'s fields and the markdown report."""

    command: str
    seconds: float
    seqik_substeps: int
    base_motion: str
    base_support: bool
    curves: list[EvalCurve]
    results: list[EvalQuery]
    full_search: list[EvalFullSearch]
    markdown: str

class DemoResult(TypedDict):
    """``demo``: ``mpao demo --json``'s fields (a part not run is None) and the report in words."""

    problems: list[dict[str, Any]]
    world: Optional[dict[str, Any]]
    mpao: Optional[dict[str, Any]]
    paper_scale: Optional[dict[str, Any]]
    text: str
