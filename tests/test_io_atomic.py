import io
import os
import sys

import pytest

from fpcell.core.errors import UsageError
from fpcell.io.atomic import display_name, read_input_bytes, write_bytes_atomic


def test_write_then_read(tmp_path):
    out = tmp_path / "a.bin"
    write_bytes_atomic(out, b"one")
    write_bytes_atomic(str(out), b"two")
    assert read_input_bytes(out) == b"two"
    assert os.listdir(tmp_path) == ["a.bin"]


def test_permissions_follow_umask(tmp_path):
    umask = os.umask(0o022)
    try:
        write_bytes_atomic(tmp_path / "a.bin", b"x")
    finally:
        os.umask(umask)
    assert (tmp_path / "a.bin").stat().st_mode & 0o777 == 0o644


@pytest.mark.parametrize("step", ["fsync", "replace"])
@pytest.mark.parametrize("error", [OSError(28, "No space left on device"), KeyboardInterrupt()])
def test_failure_leaves_no_file_and_keeps_old_output(tmp_path, monkeypatch, step, error):
    out = tmp_path / "a.bin"
    out.write_bytes(b"old")

    def fail(*args):
        raise error

    monkeypatch.setattr(os, step, fail)
    expected = UsageError if isinstance(error, OSError) else KeyboardInterrupt
    with pytest.raises(expected) as info:
        write_bytes_atomic(out, b"new")
    if expected is UsageError:
        assert str(info.value) == f"{out}: cannot write: No space left on device"
    monkeypatch.undo()
    assert os.listdir(tmp_path) == ["a.bin"]
    assert out.read_bytes() == b"old"


def test_unwritable_location_is_a_usage_error(tmp_path):
    with pytest.raises(UsageError, match="no_dir/a.bin: cannot write"):
        write_bytes_atomic(tmp_path / "no_dir" / "a.bin", b"x")
    assert os.listdir(tmp_path) == []


def test_missing_input_is_a_one_line_usage_error(tmp_path):
    with pytest.raises(UsageError) as info:
        read_input_bytes(tmp_path / "missing.npz")
    assert str(info.value) == f"{tmp_path / 'missing.npz'}: no such file"


def test_directory_input_is_a_usage_error(tmp_path):
    with pytest.raises(UsageError, match="is a directory"):
        read_input_bytes(tmp_path)


def test_dash_writes_stdout(capsysbinary):
    write_bytes_atomic("-", b"\x00\x01binary")
    assert capsysbinary.readouterr().out == b"\x00\x01binary"


def test_dash_reads_stdin(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"\xff\x00data")))
    assert read_input_bytes("-") == b"\xff\x00data"


def test_display_name():
    assert display_name("-") == "<stdin>"
    assert display_name("-", reading=False) == "<stdout>"
    assert display_name("a/b.npz") == "a/b.npz"
