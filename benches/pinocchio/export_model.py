"""Writes a robot file as the plain text model rnea_bench.cpp reads (joint placements and
inertias in Pinocchio's joint frames), using the validation harness's own parser.

    python export_model.py robot.yaml model.txt
"""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "validation"))

from robot_file import body_in_joint_frame, joint_frames, load  # noqa: E402


def main():
    robot = load(sys.argv[1])
    base = robot.base
    lines = [
        " ".join(repr(float(x)) for x in (*robot.gravity, *robot.sensor_rotation.reshape(9), *robot.sensor_origin)),
        " ".join(repr(float(x)) for x in ((base.mass, *base.com) if base else (0.0, 0.0, 0.0, 0.0))),
        str(robot.dof),
    ]
    for joint, ((r, p), link_pose) in zip(robot.joints, joint_frames(robot)):
        com, inertia = body_in_joint_frame(joint.link, link_pose)
        values = [*r.reshape(9), *p, joint.link.mass, *com,
                  inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
        lines.append(("P " if joint.prismatic else "R ") + " ".join(repr(float(x)) for x in values))
    pathlib.Path(sys.argv[2]).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
