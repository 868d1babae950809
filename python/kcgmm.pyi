"""Type stubs for the kcgmm extension module (python/module.cpp). Units: metres, degrees."""

import os
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str
POSE_SCHEMA: str

_PathLike = Union[str, os.PathLike[str]]
_ArrayLike = npt.ArrayLike
_Points = Union["PointSet", npt.ArrayLike]
# A pose record: the JSON object of a poses file (schema kcgmm.pose/1) as a dict.
_Record = dict[str, Any]
_Report = dict[str, Any]
_Records = Union[_PathLike, Sequence[Union[_Record, "Pose", tuple["Pose", _Report]]]]

class Error(RuntimeError):
    """Base of the errors raised by the kcgmm library."""

class InputError(Error, ValueError):
    """Bad input; str() is 'file:line: reason'."""

    file: str
    reason: str
    line: int

class OptionError(Error, ValueError):
    """An invalid option; str() names the field."""

class MissingFileError(InputError, FileNotFoundError):
    """A file or built-in model that does not exist."""

class PointSet:
    """One frame of points in the library's storage (structure of arrays, float32, metres)."""

    def __init__(self, points: npt.ArrayLike, voxel_size: float = 0.0, source: str = "") -> None: ...
    def __len__(self) -> int: ...
    @property
    def x(self) -> npt.NDArray[np.float32]: ...
    @property
    def y(self) -> npt.NDArray[np.float32]: ...
    @property
    def z(self) -> npt.NDArray[np.float32]: ...
    def to_numpy(self) -> npt.NDArray[np.float32]: ...
    @property
    def voxel_size(self) -> float: ...
    @property
    def source(self) -> str: ...

class Pose:
    """Centres (K, 3), rotations (K, 3, 3) world from segment frame, weights (K,)."""

    def __init__(
        self, centers: npt.ArrayLike, rotations: npt.ArrayLike, weights: Optional[npt.ArrayLike] = None
    ) -> None: ...
    def __len__(self) -> int: ...
    @property
    def centers(self) -> npt.NDArray[np.float64]: ...
    @property
    def rotations(self) -> npt.NDArray[np.float64]: ...
    @property
    def weights(self) -> npt.NDArray[np.float64]: ...
    def covariances(self, model: Model) -> npt.NDArray[np.float64]: ...
    def joint_positions(self, model: Model) -> dict[str, npt.NDArray[np.float64]]: ...
    def copy(self) -> Pose: ...
    def __copy__(self) -> Pose: ...
    def __deepcopy__(self, memo: Any) -> Pose: ...

class Model:
    """An articulated body model (constant)."""

    @property
    def name(self) -> str: ...
    @property
    def num_segments(self) -> int: ...
    @property
    def num_joints(self) -> int: ...
    @property
    def num_dof(self) -> int: ...
    @property
    def root(self) -> str: ...
    @property
    def segment_names(self) -> list[str]: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def site_names(self) -> list[str]: ...
    @property
    def segments(self) -> list[dict[str, Any]]: ...
    @property
    def joints(self) -> list[dict[str, Any]]: ...
    @property
    def rest_centers(self) -> npt.NDArray[np.float64]: ...
    def rest_pose(
        self, rotation: Optional[npt.ArrayLike] = None, translation: Optional[npt.ArrayLike] = None
    ) -> Pose: ...

def load_model(name_or_path: _PathLike) -> Model: ...
def parse_model(text: str, name: str = "<model>") -> Model: ...
def builtin_model_names() -> list[str]: ...
def forward_kinematics(
    model: Model,
    angles: Optional[Mapping[str, npt.ArrayLike]] = None,
    root_rotation: Optional[npt.ArrayLike] = None,
    root_center: Optional[npt.ArrayLike] = None,
) -> Pose: ...
def joint_angles(
    model: Model, pose: Pose
) -> tuple[dict[str, npt.NDArray[np.float64]], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def read_frame(path: _PathLike, max_points: int = 0, voxel_size: float = 0.0) -> PointSet: ...
def fit(
    model: Model,
    points: _Points,
    pose: Pose,
    *,
    m_step: str = 'default',
    max_iterations: int = 100,
    tolerance: float = 1e-07,
    parameter_tolerance: float = 0.0,
    acceleration: str = 'none',
    constraint_weight: float = 1.0,
    update_weights: bool = True,
    threads: int = 0,
    paper_orientation_steps: int = 20,
    gauss_newton_steps: int = 5,
    joint_limit_sigma: float = 0.035,
    temporal_sigma: float = 0.0,
    outlier_weight: float = 0.0,
    estimate_outlier_weight: bool = False,
    outlier_with_paper_m_step: bool = False,
) -> tuple[Pose, _Report]: ...
def e_step(
    model: Model, points: _Points, pose: Pose, *, threads: int = 0
) -> tuple[npt.NDArray[np.float64], float]: ...
def log_likelihood(model: Model, points: _Points, pose: Pose, *, threads: int = 0) -> float: ...
def objective(
    model: Model,
    points: _Points,
    pose: Pose,
    *,
    m_step: str = 'default',
    max_iterations: int = 100,
    tolerance: float = 1e-07,
    parameter_tolerance: float = 0.0,
    acceleration: str = 'none',
    constraint_weight: float = 1.0,
    update_weights: bool = True,
    threads: int = 0,
    paper_orientation_steps: int = 20,
    gauss_newton_steps: int = 5,
    joint_limit_sigma: float = 0.035,
    temporal_sigma: float = 0.0,
    outlier_weight: float = 0.0,
    estimate_outlier_weight: bool = False,
    outlier_with_paper_m_step: bool = False,
) -> dict[str, float]: ...
def default_options() -> dict[str, Any]: ...
def joint_residuals(model: Model, pose: Pose) -> dict[str, dict[str, float]]: ...
def track(
    model: Model,
    frames: Union[_PathLike, Sequence[_PathLike], Sequence[_Points]],
    init_pose: Pose,
    out: Optional[_PathLike] = None,
    *,
    on_frame: Optional[Callable[[Pose, _Report], None]] = None,
    cameras: Optional[_PathLike] = None,
    silhouettes: Optional[_PathLike] = None,
    joints: Optional[Mapping[str, Sequence[float]]] = None,
    joints_pose: Optional[Pose] = None,
    later_joints: Optional[Mapping[int, Mapping[str, Sequence[float]]]] = None,
    convention_sides: str = 'pooled',
    m_step: str = 'default',
    max_iterations: int = 100,
    tolerance: float = 1e-07,
    parameter_tolerance: float = 0.0,
    acceleration: str = 'none',
    constraint_weight: float = 1.0,
    update_weights: bool = True,
    threads: int = 0,
    paper_orientation_steps: int = 20,
    gauss_newton_steps: int = 5,
    joint_limit_sigma: float = 0.035,
    temporal_sigma: float = 0.0,
    outlier_weight: float = 0.0,
    estimate_outlier_weight: bool = False,
    outlier_with_paper_m_step: bool = False,
    first_frame: int = 0,
    max_frames: int = 0,
    frame_rate: float = 0.0,
    motion_prediction: float = 1.0,
    full_fit_when_lost: bool = True,
    lost_min_explained: float = 0.75,
    lost_max_limit: float = 0.08,
    lost_min_support: float = 0.0,
    recovery: bool = True,
    recovery_drop_per_point: float = 0.5,
    recovery_window: int = 10,
    recovery_check_first: bool = True,
    recovery_check_every: int = 0,
    recovery_lookahead: int = 5,
    recovery_on_lost: bool = False,
    recovery_lost_every: int = 0,
    recovery_look_alikes: bool = True,
    recovery_hull_search: bool = True,
    recovery_hull_every: int = 10,
    recovery_turns_deg: list[float] = [],
    recovery_min_gain: float = 0.05,
    limb_search: bool = True,
    limb_twists_deg: list[float] = [-90.0, 90.0, 180.0],
    limb_min_support: float = 0.3,
    limb_min_unexplained: float = 1.0,
    limb_every: int = 5,
    limb_search_at_loss: bool = True,
    limb_min_gain: float = 0.05,
    limb_min_gain_silhouettes: float = 0.02,
    max_points: int = 0,
    voxel_size: float = 0.0,
) -> list[tuple[Pose, _Report]]: ...
def width_defaults(model: Model) -> dict[str, Any]: ...
def start_from_joints(
    model: Model,
    init: Union[_PathLike, Mapping[str, Any]],
    *,
    calibrate: bool = True,
    check_sides: bool = True,
) -> tuple[Model, Pose, dict[str, Any]]: ...
def auto_initialize(
    model: Model,
    frames: Union[_PathLike, Sequence[_PathLike], Sequence[_Points]],
    *,
    scale: bool = True,
    subject_height: float = 0.0,
    **options: Any,
) -> tuple[Model, Pose, dict[str, Any]]: ...
def calibrate_widths(
    model: Model,
    frames: Union[_PathLike, Sequence[_PathLike], Sequence[_Points]],
    start_pose: Pose,
    segments: Optional[Sequence[str]] = None,
    *,
    width_frames: int = 5,
    **options: Any,
) -> tuple[Model, Pose, dict[str, Any]]: ...
def make_record(model: Model, pose: Pose, frame: int = 0) -> _Record: ...
def pose_from_record(model: Model, record: _Record) -> Pose: ...
def read_pose(path: _PathLike, model: Optional[Model] = None) -> Pose: ...
def read_poses(path: _PathLike) -> list[_Record]: ...
def write_poses(path: _PathLike, records: Iterable[Union[_Record, Pose, tuple[Pose, _Report]]], model: Optional[Model] = None) -> None: ...
def export_poses(
    poses: _PathLike,
    to: str,
    out: _PathLike,
    *,
    model: Optional[Model] = None,
    fps: float = 0.0,
    lowpass: float = 0.0,
    lowpass_order: int = 4,
    units: str = "m",
    sigma: float = 2.0,
    bone_names: str = "kcgmm",
    rest: str = "auto",
    up: str = "y",
) -> dict[str, Any]: ...
def evaluate(
    truth: _Records,
    estimate: _Records,
    *,
    relative_to: Optional[str] = None,
    lost_threshold: float = 0.15,
    first_frame: Optional[int] = None,
    last_frame: Optional[int] = None,
    skip: int = 0,
    model: Optional[Model] = None,
) -> dict[str, Any]: ...
