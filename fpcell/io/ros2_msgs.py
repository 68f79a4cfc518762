"""ROS 2 message definitions used in trajectory MCAP files.

Each schema is the concatenated .msg text that rosbag2 stores and mcap_ros2 / Foxglove parse:
the top-level definition, then every nested type after a line of "=" and a "MSG: pkg/Type"
line. Field lists follow the ROS 2 interfaces (builtin_interfaces, std_msgs, sensor_msgs,
trajectory_msgs); comments and constants are left out.
"""

_SEPARATOR = "=" * 80

_DEFINITIONS = {
    "builtin_interfaces/Time": "int32 sec\nuint32 nanosec",
    "builtin_interfaces/Duration": "int32 sec\nuint32 nanosec",
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id",
    "trajectory_msgs/JointTrajectoryPoint": (
        "float64[] positions\n"
        "float64[] velocities\n"
        "float64[] accelerations\n"
        "float64[] effort\n"
        "builtin_interfaces/Duration time_from_start"
    ),
    "trajectory_msgs/JointTrajectory": (
        "std_msgs/Header header\n"
        "string[] joint_names\n"
        "JointTrajectoryPoint[] points"
    ),
    "sensor_msgs/JointState": (
        "std_msgs/Header header\n"
        "string[] name\n"
        "float64[] position\n"
        "float64[] velocity\n"
        "float64[] effort"
    ),
}


def _concatenated(root: str, *nested: str) -> str:
    parts = [_DEFINITIONS[root]] + [f"{_SEPARATOR}\nMSG: {name}\n{_DEFINITIONS[name]}" for name in nested]
    return "\n".join(parts) + "\n"


JOINT_TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"
JOINT_TRAJECTORY_MSGDEF = _concatenated(
    "trajectory_msgs/JointTrajectory",
    "std_msgs/Header",
    "builtin_interfaces/Time",
    "trajectory_msgs/JointTrajectoryPoint",
    "builtin_interfaces/Duration",
)

JOINT_STATE = "sensor_msgs/msg/JointState"
JOINT_STATE_MSGDEF = _concatenated("sensor_msgs/JointState", "std_msgs/Header", "builtin_interfaces/Time")
