"""Write requirements.lock from the packages installed in the running environment.

    make lock

(``make lock`` makes a fresh venv, installs ``.[test,plot,bench,step]`` there so pip resolves
pyproject.toml's ranges afresh, then runs this script in it.) Every requirement group of
pyproject.toml must be installed; the lock pins its whole closure at the installed versions.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from lockfile import LOCK, closure, groups, render  # noqa: E402


def main() -> None:
    versions: dict[str, str] = {}
    groups_of: dict[str, set[str]] = {}
    for group, requirements in groups().items():
        for name, version in closure(requirements).items():
            versions[name] = version
            groups_of.setdefault(name, set()).add(group)
    LOCK.write_text(render(groups_of, versions))
    print(f"wrote {LOCK.name}: {len(versions)} packages")


if __name__ == "__main__":
    main()
