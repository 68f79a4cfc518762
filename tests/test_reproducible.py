"""No dependency's name or version string in fpcell's output bytes: the scanner finds planted
ones, and fpcell's trajectories and programs carry none (the whole-ply run in test_ply.py checks
every artefact of a reference run the same way)."""

import io
import zipfile
from importlib import metadata

from mcap.writer import Writer

from dependency_strings import dependency_strings
from fpcell.io.envelope import producer
from post_cases import run_post, write_input


def test_planted_strings_are_found(tmp_path):
    mcap_version = metadata.version("mcap")
    buffer = io.BytesIO()
    writer = Writer(buffer)  # the library's own writer names itself in the header
    writer.start(profile="ros2")
    writer.finish()
    (tmp_path / "library.mcap").write_bytes(buffer.getvalue())
    with zipfile.ZipFile(tmp_path / "member.npz", "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("note.txt", f"made with mcap-python/{mcap_version} and numpy".encode())
    (tmp_path / "program.src").write_text("; written by trimesh\n")
    (tmp_path / "clean.src").write_text("; six joints, a pipeline; \x93NUMPY magic\n")
    found = "\n".join(dependency_strings([tmp_path]))
    assert f"library.mcap:header" in found and mcap_version in found
    assert "member.npz:note.txt" in found and "numpy" in found
    assert "program.src" in found and "clean.src" not in found


def test_trajectory_and_programs_name_only_fpcell(tmp_path):
    traj = write_input("kr210-liner", tmp_path / "traj.mcap")
    assert producer().encode() in traj.read_bytes()  # the MCAP header's library field
    for dialect in ("krl", "rapid"):
        r = run_post(traj, tmp_path / dialect, dialect, "joint")
        assert r.exit_code == 0, r.output
    assert dependency_strings([tmp_path]) == []
