"""requirements.lock agrees with pyproject.toml and with what is installed; every import is declared."""

import ast
import sys
from importlib import metadata
from pathlib import Path

import pytest
from packaging.utils import canonicalize_name

from lockfile import ROOT, closure, groups, installed, read_lock

PINS = read_lock()
GROUPS = groups()


@pytest.mark.parametrize("group", sorted(GROUPS))
def test_every_requirement_is_pinned_within_its_range(group):
    for requirement in GROUPS[group]:
        name = canonicalize_name(requirement.name)
        assert name in PINS, f"{requirement} ({group}) has no pin in requirements.lock: run make lock"
        version, pinned_for = PINS[name]
        assert requirement.specifier.contains(version, prereleases=True), \
            f"requirements.lock pins {name}=={version}, outside pyproject.toml's {requirement}: run make lock"
        assert group in pinned_for, f"requirements.lock does not list {name} for {group}: run make lock"


@pytest.mark.parametrize("group", sorted(GROUPS))
def test_installed_groups_are_exactly_the_lock(group):
    if not all(installed(r) for r in GROUPS[group]):
        pytest.skip(f"{group} is not installed here (make bench / pip install -c requirements.lock '.[{group}]')")
    needed = closure(GROUPS[group])
    locked = {name for name, (_, pinned_for) in PINS.items() if group in pinned_for}
    assert set(needed) == locked, f"{group}: needed but not locked {sorted(set(needed) - locked)}, " \
        f"locked but not needed {sorted(locked - set(needed))}: run make lock"
    wrong = {name: (v, PINS[name][0]) for name, v in needed.items() if v != PINS[name][0]}
    assert not wrong, f"installed (version, locked version) differ: {wrong}; rerun make install"


def test_a_malformed_lock_line_is_refused(tmp_path):
    bad = tmp_path / "requirements.lock"
    bad.write_text("numpy>=2  # run\n")
    with pytest.raises(ValueError, match=r"requirements.lock:1: expected 'name==version"):
        read_lock(bad)


def _imports(folder: Path) -> set[str]:
    """Top-level modules imported anywhere under `folder` (absolute imports only)."""
    names = set()
    for path in folder.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("folder,allowed", [("fpcell", ("run", "plot", "step")), ("tests", ("run", "test", "plot"))])
def test_every_import_is_declared(folder, allowed):
    local = {"fpcell"} | {p.stem for p in (ROOT / folder).glob("*.py")}
    declared = {canonicalize_name(r.name) for group in allowed for r in GROUPS[group]}
    providers = metadata.packages_distributions()
    undeclared = {}
    for module in sorted(_imports(ROOT / folder) - local - set(sys.stdlib_module_names)):
        dists = {canonicalize_name(d) for d in providers.get(module, [module])}
        if not dists & declared:
            undeclared[module] = sorted(dists)
    assert not undeclared, f"{folder}/ imports modules of undeclared distributions {undeclared}: " \
        f"add them to pyproject.toml ({', '.join(allowed)}) and run make lock"
