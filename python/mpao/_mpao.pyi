"""Type stubs of mpao's native module (re-exported by ``mpao``)."""

from os import PathLike
from typing import Any, Callable, Optional, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

ArrayLike = Union[npt.ArrayLike, Sequence[float]]
F64 = npt.NDArray[np.float64]

class Error(Exception):
    """Every error mpao raises (besides ValueError for bad arrays)."""

class RobotError(Error):
    """A robot could not be built or solved for (URDF, link, joints)."""

class WorldError(Error):
    """A world could not be generated, read or queried (ids, files)."""

class ModelError(Error):
    """A model directory could not be read or does not fit."""

class QueryError(Error):
    """A query could not run (object, view, view files)."""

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

class Robot:
    """A robot arm as a serial chain from its URDF's root link to a tip link."""

    @staticmethod
    def panda(tip_link: str = "panda_hand_tcp") -> "Robot":
        """The built-in Franka Panda."""
    @staticmethod
    def from_urdf(path: Union[str, PathLike[str]], tip_link: str, root_link: Optional[str] = None) -> "Robot":
        """A robot read from a URDF file, the chain from ``root_link`` (default: the URDF's root link)
        to ``tip_link``; poses are in ``root_link``'s frame."""
    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> "Robot":
        """A robot directory from ``mpao robot import``: the chain the CLI's ``--robot DIR`` plans with."""
    @property
    def dof(self) -> int:
        """Number of moving joints."""
    @property
    def tip_link(self) -> str:
        """The link FK reports and IK solves for."""
    @property
    def root_link(self) -> str:
        """The link whose frame poses are in (the chain's first link)."""
    @property
    def joint_names(self) -> list[str]:
        """The moving joints' names, root to tip."""
    @property
    def lower_limits(self) -> F64:
        """Lower joint limits ``(dof,)``."""
    @property
    def upper_limits(self) -> F64:
        """Upper joint limits ``(dof,)``."""
    def fk(self, q: ArrayLike) -> F64:
        """Tip pose: ``(dof,)`` → ``(4, 4)``; ``(n, dof)`` → ``(n, 4, 4)``."""
    def jacobian(self, q: ArrayLike) -> F64:
        """Geometric Jacobian (linear rows first): ``(dof,)`` → ``(6, dof)``; ``(n, dof)`` → ``(n, 6, dof)``."""
    def ik(
        self,
        target: ArrayLike,
        seed: Optional[ArrayLike] = None,
        restarts: int = 100,
        rng_seed: int = 0,
        position_tolerance: float = 1e-5,
        rotation_tolerance: float = 1e-5,
        max_iterations: int = 60,
    ) -> IkResult:
        """IK for the tip at ``target`` (4 × 4): ``q`` (None unless converged), ``converged``,
        ``position_error_m``, ``rotation_error_rad``, ``iterations``, ``restarts``, ``failure``."""

class TaskPath:
    """An end-effector task path (line for drawers, arc for hinges) in the robot's base frame."""

    @staticmethod
    def line(start: ArrayLike, direction: ArrayLike, length: float) -> "TaskPath":
        """The grasp translating from ``start`` along ``direction`` by ``length`` metres."""
    @staticmethod
    def arc(start: ArrayLike, axis_point: ArrayLike, axis_direction: ArrayLike, angle: float) -> "TaskPath":
        """The grasp turning from ``start`` by ``angle`` radians about an axis, right-handed."""
    def waypoints(self, n: int = 10) -> F64:
        """``n`` evenly spaced poses from closed to open, ``(n, 4, 4)``."""

def seqik(
    robot: Robot,
    theta0: ArrayLike,
    path: TaskPath,
    waypoints: Optional[ArrayLike] = None,
    substeps: int = 3,
) -> SeqikResult:
    """SeqIK from ``theta0`` along the path's 10 waypoints (or ``waypoints`` ``(n, 4, 4)``), checked
    with the paper's metric; ``mpao seqik``'s fields, ``trajectory`` ``(states, dof)``."""

class World:
    """An ArtObjSim world: scenes of static boxes with articulated objects."""

    @staticmethod
    def generate(preset: str = "small", seed: int = 0) -> "World":
        """A procedurally generated world (``"paper"`` or ``"small"``)."""
    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> "World":
        """A world directory (from ``mpao world generate`` or ``mpao world import``)."""
    def save(self, path: Union[str, PathLike[str]]) -> None:
        """Writes the world as ``mpao world generate --out`` does (created if needed); a directory
        holding another world is refused with ``WorldError`` and left as it was."""
    @property
    def objects(self) -> tuple[ObjectInfo, ...]:
        """``id``, ``scene``, ``split``, ``type``, ``category``, ``range``, ``waypoints`` ``(10, 4, 4)``;
        built once per world and shared by every access (copy a dict before changing it)."""
    def object(self, object_id: str) -> ObjectInfo:
        """The dict of ``object_id`` as ``objects`` holds it; ``WorldError`` naming an unknown id."""
    def task_path(self, object_id: str, base: Optional[ArrayLike] = None) -> TaskPath:
        """The object's task path in the scene's frame, or with ``base`` ``(x, y, height, yaw)``
        in the frame of the arm's root on that base (where ``seqik`` and ``Robot.fk`` work)."""
    def render(self, object_id: str, view: int = 0, seed: int = 0) -> ViewImages:
        """``rgb`` ``(H, W, 3)`` uint8 (with the target marker), ``depth`` ``(H, W)`` float32 m,
        ``ids`` uint16, ``intrinsics`` 3 × 3, ``scene_from_camera`` 4 × 4, ``handle_pixel``."""

def check(
    world: World,
    object_id: str,
    base: ArrayLike,
    arm: ArrayLike,
    yaw: Optional[float] = None,
    substeps: int = 3,
) -> CheckResult:
    """The paper's feasibility check of one θ0: ``base`` ``(x, y, height, yaw)`` as ``plan`` and
    ``search`` give it (or ``(x, y, height)``, facing the handle unless ``yaw``), arm ``(7,)``;
    ``mpao check``'s fields."""

def search(world: World, object_id: str, order_seed: int = 0) -> SearchResult:
    """Full-information search over Θ until the first feasible plan (releases the GIL)."""

class Model:
    """A trained MPAO ranking network with the Θ it ranks."""

    @staticmethod
    def load(
        path: Optional[Union[str, PathLike[str]]] = None,
        robot: Optional[Union[str, PathLike[str]]] = None,
    ) -> "Model":
        """A model directory (from ``mpao train``), or the shipped model when None, planning for
        ``robot`` (a directory from ``mpao robot import``; the built-in Panda when None), the
        robot its Θ was made for."""
    def rank(self, rgb: npt.NDArray[np.uint8], handle_pixel: ArrayLike) -> F64:
        """f's scores of the 7040 candidates, ``(40, 11, 16)`` (arm × 4 + height, grid row, column)."""
    def plan(
        self,
        world: World,
        object_id: str,
        view: int = 0,
        seed: int = 0,
        rgb: Optional[npt.NDArray[np.uint8]] = None,
        depth: Optional[ArrayLike] = None,
        camera: Optional[dict[str, ArrayLike]] = None,
        max_tries: int = 100,
        base_support: bool = True,
        out: Optional[Union[str, PathLike[str]]] = None,
    ) -> PlanResult:
        """One MPAO query: ``mpao plan --json``'s fields, ``trajectory`` ``(states, dof)``,
        ``scores`` ``(40, 11, 16)`` and the ``view_images`` it saw; with ``out``, writes there
        what ``mpao plan --out`` writes (pictures, ``plan.glb`` and ``plan.html``)."""
    def plan_frame(
        self,
        rgb: npt.NDArray[np.uint8],
        depth: ArrayLike,
        camera: dict[str, Any],
        pixel: Optional[ArrayLike] = None,
        detector: str = "geometric",
        max_tries: int = 100,
        out: Optional[Union[str, PathLike[str]]] = None,
    ) -> FramePlanResult:
        """Plans from one camera frame alone, no world (``mpao plan --rgbd P --detect D``
        without ``--world``): ``rgb`` ``(H, W, 3)`` uint8, ``depth`` ``(H, W)`` uint16 mm or
        float m, ``camera`` the camera file's dict. Returns that command's JSON fields, with
        ``frame`` = ``"camera floor frame"``, ``detection`` and ``trajectory`` ``(states, dof)``."""

def label(
    world_dir: Union[str, PathLike[str]],
    out: Union[str, PathLike[str]],
    shard: str = "0/1",
    substeps: int = 3,
    early_rejection: bool = True,
    progress: Optional[Callable[[dict[str, Any]], None]] = None,
    base_motion: str = "fixed",
    robot: Optional[Union[str, PathLike[str]]] = None,
) -> LabelCounts:
    """Labels every candidate of every object as ``mpao label`` does (resumable, shardable);
    ``progress`` gets ``{"event": "start"|"labelled", …}``; ``base_motion`` is ``"fixed"`` or
    ``"holonomic"`` (``--base-motion``); ``robot`` a robot directory (``--robot``; the built-in
    Panda when None). Returns ``labelled`` and ``in_shard``."""

def train(
    data: Union[str, PathLike[str]],
    out: Union[str, PathLike[str]],
    world_dir: Optional[Union[str, PathLike[str]]] = None,
    epochs: int = 12,
    batch_size: int = 32,
    learning_rate: float = 1e-3,
    views: int = 2,
    seed: int = 0,
    listwise_weight: float = 0.05,
    arch: str = "resnet18-w16",
    progress: Optional[Callable[[dict[str, Any]], None]] = None,
) -> list[EpochMetrics]:
    """Trains the ranking network as ``mpao train`` does (resumable); ``progress`` gets
    ``{"event": "start"|"step"|"epoch"|"message", …}``. Ctrl-C or an exception raised by
    ``progress`` stops it after the step in hand, keeping every finished epoch for the same call
    to resume from. Returns the per-epoch metrics."""

def run_cli(argv: Sequence[str]) -> int:
    """Runs the ``mpao`` command line in this process (``argv[0]`` is the program name) and
    returns its exit status; the ``mpao`` console script calls it."""
