"""Node status codes of the task graph (stored as uint8; names recorded in the artefact)."""

from enum import IntEnum


class Status(IntEnum):
    """Why a node (task point, positioner sample, IK branch) is or is not admissible, in the
    order the tests run: the first failed test names the node."""

    OK = 0
    NO_IK = 1          # the flange target is out of reach for this branch
    JOINT_LIMIT = 2    # no ±2π variant of the branch is inside the joint limits
    SINGULAR = 3       # inside the configured singularity margin
    COLLISION = 4      # a collision pair of the cell model touches
    UNCHECKED = 5      # passed every other test; collision not checked yet (lazy mode)


STATUS_NAMES = tuple(s.name for s in Status)
ADMISSIBLE = (Status.OK, Status.UNCHECKED)
