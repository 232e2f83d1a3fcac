"""Robot dynamics from Denavit-Hartenberg robot files and URDFs, batched over numpy arrays.

    import dh_dynamics as dh
    robot = dh.Robot("kuka_kr1000.yaml")    # a robot file, a URDF, or a bundled robot's name
    w = robot.base_wrench(q, qd, qdd)        # (6,) for (N,) inputs, (k, 6) for (k, N) inputs
    fit = dh.identify(robot, "log.csv")      # fit.report (a dict), fit.robot_file (YAML)

The runtime model of dh-dynamics (the Rust crate `dh-model`), each function of its API
evaluated in Rust over the rows of a batch; see docs/python.md.
"""

from ._native import (
    BUNDLED_ROBOTS,
    Fit,
    IdentificationError,
    LogError,
    Robot,
    RobotFileError,
    identify,
    set_threads,
    threads,
)

__all__ = [
    "BUNDLED_ROBOTS",
    "Fit",
    "IdentificationError",
    "LogError",
    "Robot",
    "RobotFileError",
    "identify",
    "set_threads",
    "threads",
]
