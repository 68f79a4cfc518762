"""The install lock (requirements.lock): its format, and the packages each requirement group of
pyproject.toml needs. Shared by tests/test_lock.py and scripts/lock.py.

A lock line is ``name==version  # group, group`` with the groups of pyproject.toml that need
the package: ``build`` (build-system.requires, plus pip), ``run`` (project.dependencies) and one
per optional extra (``test``, ``plot``, ...). ``make install`` passes the file to pip as
constraints, so only what a command asks for is installed, at exactly the locked version.
"""

import re
import tomllib
from importlib import metadata
from pathlib import Path

from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements.lock"
PYPROJECT = ROOT / "pyproject.toml"
_LINE = re.compile(r"(?P<name>[A-Za-z0-9._-]+)==(?P<version>[^\s#]+)\s*#\s*(?P<groups>[a-z, ]+)")


def groups() -> dict[str, list[Requirement]]:
    """pyproject.toml's requirement groups: group name -> requirements."""
    project = tomllib.loads(PYPROJECT.read_text())
    out = {
        "build": [Requirement(r) for r in project["build-system"]["requires"]] + [Requirement("pip")],
        "run": [Requirement(r) for r in project["project"]["dependencies"]],
    }
    for extra, requirements in project["project"]["optional-dependencies"].items():
        out[extra] = [Requirement(r) for r in requirements]
    return out


def read_lock(path: Path = LOCK) -> dict[str, tuple[str, set[str]]]:
    """The lock: canonical package name -> (version, groups). ValueError on a malformed line."""
    pins = {}
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        match = _LINE.fullmatch(line.strip())
        if not match:
            raise ValueError(f"{path.name}:{number}: expected 'name==version  # group, ...', got {line!r}")
        names = {g.strip() for g in match["groups"].split(",")}
        pins[canonicalize_name(match["name"])] = (match["version"], names)
    return pins


def closure(requirements: list[Requirement]) -> dict[str, str]:
    """Every installed distribution that `requirements` need, directly or through the
    requirements of what they need (markers and extras applied): canonical name -> installed
    version. PackageNotFoundError if one is not installed."""
    found: dict[str, str] = {}
    todo = [(r, "") for r in requirements]
    seen: set[tuple[str, str]] = set()
    while todo:
        requirement, extra = todo.pop()
        if requirement.marker and not requirement.marker.evaluate({**default_environment(), "extra": extra}):
            continue
        name = canonicalize_name(requirement.name)
        for wanted in [""] + sorted(requirement.extras):
            if (name, wanted) in seen:
                continue
            seen.add((name, wanted))
            dist = metadata.distribution(name)
            found[name] = dist.version
            todo += [(Requirement(r), wanted) for r in dist.requires or []]
    return found


def installed(requirement: Requirement) -> bool:
    try:
        metadata.distribution(requirement.name)
    except metadata.PackageNotFoundError:
        return False
    return True


def render(groups_of: dict[str, set[str]], versions: dict[str, str]) -> str:
    """The lock's text for packages `versions` (name -> version), each needed by `groups_of`."""
    head = [
        "# Exact versions of every package that make install, make bench and CI install (pip",
        "# constraints: a command installs only what it asks for). pyproject.toml keeps the ranges.",
        "# Regenerate with `make lock` (resolves pyproject.toml afresh in a new venv), review the diff,",
        "# and commit it with the change that needs it. After each pin: the groups that need it.",
    ]
    lines = [f"{name}=={versions[name]}  # {', '.join(sorted(groups_of[name]))}" for name in sorted(versions)]
    return "\n".join(head + lines) + "\n"
