"""Type stubs of dh_dynamics (the compiled module dh_dynamics._native); docs/python.md."""

import os
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

BUNDLED_ROBOTS: list[str]

class RobotFileError(ValueError):
    """A robot file or URDF that cannot be read or is not valid; one line per problem,
    `file:line:column: key.path: what is wrong`."""

    file: str
    lines: list[str]

class LogError(ValueError):
    """A log that cannot be read or used, `file:line: what is wrong` (for arrays the line is
    the row's index)."""

    file: str
    line: Optional[int]
    message: str

class IdentificationError(ValueError):
    """An identification that cannot run."""

class Robot:
    """A robot evaluated by the runtime model of dh-dynamics. Joint vectors are (N,) for one
    state or (k, N) for k states; results share the leading axis."""

    def __init__(
        self,
        path: PathLike,
        *,
        tip: Optional[str] = None,
        lock: Optional[Mapping[str, float]] = None,
        name: Optional[str] = None,
    ) -> None: ...
    @staticmethod
    def from_str(
        text: str,
        *,
        tip: Optional[str] = None,
        lock: Optional[Mapping[str, float]] = None,
        name: Optional[str] = None,
    ) -> "Robot": ...
    @property
    def dof(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def joint_types(self) -> list[str]: ...
    @property
    def total_mass(self) -> float: ...
    @property
    def gravity(self) -> Array: ...
    @property
    def capsule_links(self) -> list[int]: ...
    @property
    def capsule_radii(self) -> Array: ...
    @property
    def payload(self) -> Optional[Array]: ...
    def with_payload(self, mass: float, com: ArrayLike, inertia: ArrayLike) -> "Robot": ...
    def to_robot_file(
        self, name: Optional[str] = None, description: Optional[str] = None
    ) -> str: ...
    # One per row of the API table (core/src/api.rs).
    def base_wrench(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array: ...
    def gravity_wrench(self, q: ArrayLike) -> Array: ...
    def joint_torques(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array: ...
    def drive_torques(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array: ...
    def base_momentum(self, q: ArrayLike, qd: ArrayLike) -> Array: ...
    def base_wrench_and_joint_torques(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike
    ) -> Tuple[Array, Array]: ...
    def payload_regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array: ...
    def mass_matrix(self, q: ArrayLike) -> Array: ...
    def bias_torques(self, q: ArrayLike, qd: ArrayLike) -> Array: ...
    def coriolis_torques(self, q: ArrayLike, qd: ArrayLike) -> Array: ...
    def gravity_torques(self, q: ArrayLike) -> Array: ...
    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> Array: ...
    def drive_forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> Array: ...
    def capsules(self, q: ArrayLike) -> Array: ...
    def joint_axes(self, q: ArrayLike) -> Array: ...

class Fit:
    """The result of `identify`."""

    @property
    def report(self) -> dict[str, Any]: ...
    @property
    def robot_file(self) -> str: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def source(self) -> str: ...

def identify(
    robot: Robot,
    log: Union[PathLike, Mapping[str, ArrayLike]],
    *,
    source: Optional[str] = None,
    held_out: float = 0.25,
    sigma: Optional[Sequence[float]] = None,
    total_mass: Optional[float] = None,
    cutoff: float = 20.0,
) -> Fit: ...

def set_threads(threads: Optional[int] = None) -> None:
    """Threads a large batch is split over (None: as many as the machine has; 1: the calling
    thread only)."""

def threads() -> int: ...
