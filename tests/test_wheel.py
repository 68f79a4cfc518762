"""The wheel carries the reference cells: built from the project, installed outside the checkout,
it finds a cell by name from any directory."""

import os
import shutil
import subprocess
import sys
import zipfile
from importlib.metadata import version
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SETUPTOOLS = int(version("setuptools").split(".")[0])


def run(*args, **kwargs) -> subprocess.CompletedProcess:
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True, **kwargs)
    assert r.returncode == 0, r.stdout + r.stderr
    return r


@pytest.mark.slow
@pytest.mark.skipif(SETUPTOOLS < 77, reason="building without build isolation needs setuptools>=77 "
                                            "(project.license is an SPDX string) in the venv")
def test_installed_wheel_finds_reference_cells_by_name(tmp_path):
    # build from a copy: no build/ or egg-info in the checkout, and no stale build/lib file in the wheel
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src)
    for name in ("fpcell", "configs"):  # configs: fpcell/config/default.yaml links into it
        shutil.copytree(ROOT / name, src / name, symlinks=True, ignore=shutil.ignore_patterns("__pycache__"))
    pip = (sys.executable, "-m", "pip", "--disable-pip-version-check", "-q")
    run(*pip, "wheel", "--no-deps", "--no-build-isolation", "-w", tmp_path / "dist", src)
    wheel, = (tmp_path / "dist").glob("fpcell-*.whl")
    files = set(zipfile.ZipFile(wheel).namelist())
    cells = sorted(d.name for d in (ROOT / "cells").iterdir())
    assert {f"fpcell/cells/{c}/{f.name}" for c in cells for f in (ROOT / "cells" / c).iterdir()} <= files

    site = tmp_path / "site"
    run(*pip, "install", "--no-deps", "--no-index", "--target", site, wheel)
    work = tmp_path / "work"  # outside the checkout; the dependencies come from this venv
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "FPCELL_CELLS"} | {"PYTHONPATH": str(site)}
    run(site / "bin" / "fp-path", "--cell", "planar-2r", "-o", "out.npz", cwd=work, env=env)
    assert (work / "out.npz").is_file()
    where = "from fpcell.cell.model import resolve_cell_dir; print(resolve_cell_dir('planar-2r'))"
    r = run(sys.executable, "-c", where, cwd=work, env=env)
    assert Path(r.stdout.strip()) == site / "fpcell" / "cells" / "planar-2r"
