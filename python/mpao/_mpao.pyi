"""Type stubs of mpao's native module (re-exported by ``mpao``)."""

from os import PathLike
from typing import Any, Callable, Optional, Sequence, Union, final

import numpy as np
import numpy.typing as npt

from mpao.types import (
    F64,
    ArrayLike,
    CheckResult,
    DemoResult,
    EpochMetrics,
    EvalResult,
    FramePlanResult,
    IkResult,
    LabelCounts,
    ObjectInfo,
    PlanResult,
    SearchResult,
    SeqikResult,
    ViewImages,
)

__all__ = [
    "Error", "RobotError", "WorldError", "ModelError", "QueryError", "Robot", "TaskPath", "World",
    "Model", "seqik", "check", "search", "label", "train", "eval", "demo", "run_cli",
]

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

@final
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

@final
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

@final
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

@final
class Model:
    """A trained MPAO ranking network with the Θ it ranks."""

    @staticmethod
    def load(
        path: Optional[Union[str, PathLike[str]]] = None,
        robot: Optional[Union[str, PathLike[str]]] = None,
        base_motion: Optional[str] = None,
    ) -> "Model":
        """A model directory (from ``mpao train``), or the shipped model when None (the fixed-base
        one, or with ``base_motion="holonomic"`` the one trained with base motion; given with
        ``path``, ``base_motion`` must be the model's), planning for ``robot`` (a directory from
        ``mpao robot import``; the built-in Panda when None), the robot its Θ was made for."""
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

def demo(
    out: Union[str, PathLike[str]],
    quick: bool = False,
    builtin_only: bool = False,
    random_theta0: int = 1000,
    seed: int = 1,
    world_seed: int = 0,
    epochs: int = 8,
    train_views: int = 6,
    per_type: int = 20,
    progress: Optional[Callable[[dict[str, Any]], None]] = None,
) -> DemoResult:
    """``mpao demo``'s pipeline into ``out`` (the same files): the built-in problems, then unless
    ``builtin_only`` the ``small`` world searched, labelled, trained and evaluated, then unless
    ``quick`` the shipped model at paper scale. ``progress`` gets ``{"event": "message"|
    "label_start"|"labelled"|"epoch"|"eval_start"|"evaluated"|"view_written", …}``. Ctrl-C or an
    exception raised by ``progress`` stops it after the step in hand. Returns ``mpao demo
    --json``'s fields and ``text``, the report in words."""
    ...

def eval(
    world_dir: Union[str, PathLike[str]],
    out: Union[str, PathLike[str]],
    split: str = "test",
    model: Optional[Union[str, PathLike[str]]] = None,
    methods: Optional[Sequence[str]] = None,
    imitation: Optional[Union[str, PathLike[str]]] = None,
    max_tries: int = 100,
    seed: int = 0,
    per_type: Optional[int] = None,
    base_support: bool = True,
    base_motion: Optional[str] = None,
    robot: Optional[Union[str, PathLike[str]]] = None,
    progress: Optional[Callable[[dict[str, Any]], None]] = None,
) -> EvalResult:
    """MPAO and its baselines on ``split`` as ``mpao eval`` runs them, the same report written
    into ``out``; ``methods`` are ``mpao eval --methods``' names (``"mpao"``, ``"mpao-image"``,
    ``"no-nn"``, ``"random"``, ``"ik-init"``, ``"il"``, ``"il-loose"``), ``model`` the shipped
    model of ``base_motion`` when None. ``progress`` gets ``{"event": "start"|"evaluated"|
    "message", …}``. Ctrl-C or an exception raised by ``progress`` stops it after the objects in
    hand, writing nothing. Returns ``eval.json``'s fields and ``markdown``."""

def run_cli(argv: Sequence[str]) -> int:
    """Runs the ``mpao`` command line in this process (``argv[0]`` is the program name) and
    returns its exit status; the ``mpao`` console script calls it."""
