import io
import os
import pickle
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from fpcell.core.errors import ArtefactError, UsageError
from fpcell.io.envelope import Envelope, dump_envelope
from fpcell.io.npz import ENVELOPE_MEMBER, pack_npz, read_npz, unpack_npz, write_npz

ENV = Envelope.new("graph", (1, 2), {"path": "sha256:" + "0" * 64}, {"samples": 36}, {"nodes": 4})

dtypes = hnp.scalar_dtypes() | hnp.byte_string_dtypes(max_len=4) | hnp.unicode_string_dtypes(max_len=4)
array_dicts = st.dictionaries(
    st.from_regex(r"[a-z_][a-z0-9_.]{0,8}", fullmatch=True),
    hnp.arrays(dtypes, hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4)),
    max_size=4,
)


def assert_same_arrays(got: dict, want: dict):
    assert sorted(got) == sorted(want)
    for name, array in want.items():
        assert got[name].dtype == array.dtype, name
        assert got[name].shape == array.shape, name
        assert got[name].tobytes() == np.ascontiguousarray(array).tobytes(), name


def sample_arrays() -> dict:
    return {
        "t": np.linspace(0.0, 1.0, 5),
        "empty": np.zeros((0,)),
        "empty_2d": np.zeros((0, 3), dtype=np.int32),
        "scalar": np.array(7.5),
        "flags": np.array([True, False]),
        "int8": np.array([-128, 127], dtype=np.int8),
        "uint64": np.array([2**64 - 1], dtype=np.uint64),
        "f32": np.array([[1.5, -0.0]], dtype=np.float32),
        "big_endian": np.arange(3, dtype=">f8"),
        "complex": np.array([1 + 2j]),
        "text": np.array(["course_a", "b"]),
        "bytes": np.array([b"ab", b""]),
        "dates": np.array(["2024-01-01"], dtype="datetime64[D]"),
        "records": np.array([(1, 2.0)], dtype=[("i", "<i4"), ("x", "<f8")]),
        "fortran": np.asfortranarray(np.arange(6.0).reshape(2, 3)),
        "nan": np.array([np.nan, np.inf, -np.inf]),
    }


def test_round_trip_various_dtypes_and_shapes(tmp_path):
    arrays = sample_arrays()
    write_npz(tmp_path / "g.npz", ENV, arrays)
    envelope, got = read_npz(tmp_path / "g.npz", "graph", 1)
    assert envelope == ENV
    assert_same_arrays(got, arrays)


def test_no_arrays_round_trip(tmp_path):
    write_npz(tmp_path / "g.npz", ENV, {})
    assert read_npz(tmp_path / "g.npz", "graph", 1) == (ENV, {})


@settings(max_examples=60, deadline=None)
@given(arrays=array_dicts)
def test_random_arrays_round_trip_exactly(arrays):
    got, extra = unpack_npz(pack_npz(arrays), "x.npz")
    assert extra == {}
    assert_same_arrays(got, arrays)


@settings(max_examples=20, deadline=None)
@given(arrays=array_dicts)
def test_same_inputs_give_same_bytes(arrays):
    reordered = dict(reversed(list(arrays.items())))
    assert pack_npz(arrays) == pack_npz(reordered)


def test_written_files_are_byte_identical(tmp_path):
    arrays = sample_arrays()
    write_npz(tmp_path / "a.npz", ENV, arrays)
    write_npz(tmp_path / "b.npz", ENV, dict(reversed(list(arrays.items()))))
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()


def test_memory_layout_does_not_change_bytes():
    c = np.arange(12.0).reshape(3, 4)
    assert pack_npz({"a": c}) == pack_npz({"a": np.asfortranarray(c)})
    assert pack_npz({"a": c[:, ::2]}) == pack_npz({"a": np.ascontiguousarray(c[:, ::2])})


def test_bytes_identical_across_processes(tmp_path):
    script = (
        "import numpy as np, sys\n"
        "from fpcell.io.envelope import Envelope\n"
        "from fpcell.io.npz import write_npz\n"
        "env = Envelope.new('graph', (1, 2), {'b': 'sha256:' + '1' * 64, 'a': 'sha256:' + '0' * 64},"
        " {'z': 1, 'a': [0.1, 2]}, {})\n"
        "write_npz(sys.argv[1], env, {'q': np.linspace(0, 1, 7), 'k': np.arange(3)})\n"
    )
    for name, seed in (("a.npz", "1"), ("b.npz", "2")):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        subprocess.run([sys.executable, "-c", script, str(tmp_path / name)], check=True, env=env)
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()


def test_fixed_zip_metadata(tmp_path):
    write_npz(tmp_path / "g.npz", ENV, {"b": np.zeros(2), "a": np.ones(2)})
    with zipfile.ZipFile(tmp_path / "g.npz") as zf:
        infos = zf.infolist()
    assert [i.filename for i in infos] == [ENVELOPE_MEMBER, "a.npy", "b.npy"]
    assert {i.date_time for i in infos} == {(1980, 1, 1, 0, 0, 0)}
    assert {i.compress_type for i in infos} == {zipfile.ZIP_DEFLATED}
    assert {i.create_system for i in infos} == {3}


def test_plain_numpy_opens_it(tmp_path):
    arrays = {"q": np.arange(6.0).reshape(2, 3), "course": np.array([0, -1], dtype=np.int32)}
    write_npz(tmp_path / "g.npz", ENV, arrays)
    with np.load(tmp_path / "g.npz", allow_pickle=False) as npz:
        np.testing.assert_array_equal(npz["q"], arrays["q"])
        np.testing.assert_array_equal(npz["course"], arrays["course"])


def one_line_artefact_error(path, kind="graph", major=1) -> str:
    with pytest.raises(ArtefactError) as info:
        read_npz(path, kind, major)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: ")
    return message


def test_refuses_other_kind(tmp_path):
    write_npz(tmp_path / "g.npz", ENV, {})
    assert "is a 'graph' artefact, expected 'path'" in one_line_artefact_error(tmp_path / "g.npz", "path")


def test_refuses_newer_major_accepts_older_minor(tmp_path):
    path = tmp_path / "g.npz"
    write_npz(path, Envelope.new("graph", (2, 0), {}, {}, {}), {})
    assert "schema 2.0 is newer than this fpcell reads (1.x)" in one_line_artefact_error(path)
    write_npz(path, Envelope.new("graph", (1, 0), {}, {}, {}), {"a": np.zeros(1)})
    envelope, arrays = read_npz(path, "graph", 1)
    assert envelope.schema == (1, 0) and list(arrays) == ["a"]


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_refuses_truncated_file(tmp_path_factory, data):
    whole = pack_npz(sample_arrays(), {ENVELOPE_MEMBER: dump_envelope(ENV).encode()})
    cut = data.draw(st.integers(0, len(whole) - 1))
    path = tmp_path_factory.mktemp("cut") / "g.npz"
    path.write_bytes(whole[:cut])
    assert "not a valid fpcell .npz (truncated or corrupt)" in one_line_artefact_error(path)


@settings(max_examples=40, deadline=None)
@given(garbage=st.binary(max_size=300))
def test_refuses_garbage(tmp_path_factory, garbage):
    path = tmp_path_factory.mktemp("junk") / "g.npz"
    path.write_bytes(garbage)
    one_line_artefact_error(path)


def test_refuses_flipped_byte_in_array_data(tmp_path):
    path = tmp_path / "g.npz"
    write_npz(path, ENV, {"a": np.arange(1000.0)})
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    assert "not a valid fpcell .npz" in one_line_artefact_error(path)


def test_refuses_npz_without_envelope(tmp_path):
    path = tmp_path / "plain.npz"
    np.savez(path, a=np.zeros(3))
    assert f"no {ENVELOPE_MEMBER} member" in one_line_artefact_error(path)


def test_refuses_unexpected_member(tmp_path):
    path = tmp_path / "g.npz"
    path.write_bytes(pack_npz({}, {ENVELOPE_MEMBER: dump_envelope(ENV).encode(), "notes.txt": b"hi"}))
    assert "unexpected members ['notes.txt']" in one_line_artefact_error(path)


def test_missing_file_is_a_usage_error(tmp_path):
    with pytest.raises(UsageError, match="missing.npz: no such file"):
        read_npz(tmp_path / "missing.npz", "graph", 1)


UNPICKLED = []


def record_unpickling():
    UNPICKLED.append(True)
    return "boom"


class Boom:
    def __reduce__(self):
        return (record_unpickling, ())


def test_pickled_member_is_never_unpickled(tmp_path):
    buf = io.BytesIO()
    np.save(buf, np.array([Boom()], dtype=object), allow_pickle=True)
    assert pickle.loads(pickle.dumps(Boom())) == "boom" and UNPICKLED == [True]
    UNPICKLED.clear()
    path = tmp_path / "evil.npz"
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr(ENVELOPE_MEMBER, dump_envelope(ENV))
        zf.writestr("payload.npy", buf.getvalue())
    assert "allow_pickle=False" in one_line_artefact_error(path)
    assert UNPICKLED == []


@pytest.mark.parametrize(
    "arrays",
    [
        {"ok": np.zeros(2), "objects": np.array([1, "a"], dtype=object)},
        {"records": np.zeros(1, dtype=[("x", "O")])},
        {"list": [1.0, 2.0]},
        {"bad/name": np.zeros(1)},
        {"": np.zeros(1)},
    ],
)
def test_refused_arrays_leave_existing_output_untouched(tmp_path, arrays):
    path = tmp_path / "g.npz"
    write_npz(path, ENV, {"old": np.ones(1)})
    before = path.read_bytes()
    with pytest.raises(ValueError):
        write_npz(path, ENV, arrays)
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["g.npz"]


def test_refused_arrays_leave_no_new_file(tmp_path):
    with pytest.raises(ValueError, match="Python objects"):
        write_npz(tmp_path / "g.npz", ENV, {"o": np.array([None])})
    assert os.listdir(tmp_path) == []


def test_failure_while_writing_leaves_no_file(tmp_path, monkeypatch):
    def fail(*args):
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(os, "fsync", fail)
    with pytest.raises(UsageError, match="g.npz: cannot write: Input/output error"):
        write_npz(tmp_path / "g.npz", ENV, {"a": np.zeros(3)})
    assert os.listdir(tmp_path) == []


def test_dash_round_trip_through_stdout_and_stdin(capsysbinary, monkeypatch):
    write_npz("-", ENV, {"a": np.arange(3)})
    data = capsysbinary.readouterr().out
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data)))
    envelope, arrays = read_npz("-", "graph", 1)
    assert envelope == ENV
    np.testing.assert_array_equal(arrays["a"], np.arange(3))


def test_stdin_errors_name_stdin(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"junk")))
    with pytest.raises(ArtefactError, match="^<stdin>: not a valid fpcell .npz"):
        read_npz("-", "graph", 1)


def test_incompressible_member_is_stored_and_reads_back(tmp_path):
    noise = np.random.default_rng(0).random(300_000)  # 2.4 MB of float noise: deflate saves ~nothing
    ramp = np.arange(300_000, dtype=np.float64)
    data = pack_npz({"noise": noise, "ramp": ramp})
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        kinds = {i.filename: i.compress_type for i in zf.infolist()}
    assert kinds == {"noise.npy": zipfile.ZIP_STORED, "ramp.npy": zipfile.ZIP_DEFLATED}
    arrays, _ = unpack_npz(data, "x.npz")
    assert np.array_equal(arrays["noise"], noise) and np.array_equal(arrays["ramp"], ramp)
    assert pack_npz({"noise": noise, "ramp": ramp}) == data
