import io
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from mcap.reader import make_reader
from mcap.records import Attachment, Channel, DataEnd, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.writer import Writer

from fpcell.core.errors import ArtefactError, UsageError
from fpcell.io import (
    Envelope,
    JointSeries,
    TrajectoryArtefact,
    read_trajectory,
    trajectory_mcap,
    write_npz,
    write_trajectory,
)
from fpcell.io.envelope import producer
from fpcell.io.npz import pack_npz
from fpcell.io.ros2_msgs import JOINT_STATE_MSGDEF, JOINT_TRAJECTORY, JOINT_TRAJECTORY_MSGDEF

NAMES = ("a1", "a2", "a3", "a4", "a5", "a6", "e1")
ENV = Envelope.new("plan", (1, 1), {"graph": "sha256:" + "1" * 64}, {"fine": True}, {"cycle_time_s": 12.5})


def series(n: int, t0: float = 0.0, dt: float = 0.1, qd: bool = True, qdd: bool = True, seed: int = 0):
    rng = np.random.default_rng(seed)
    t = t0 + dt * np.arange(n) + 1e-4 * rng.random(n)  # times that are not whole nanoseconds
    q = rng.normal(size=(n, len(NAMES)))
    return JointSeries(
        t, q, rng.normal(size=q.shape) if qd else None, rng.normal(size=q.shape) if qdd else None
    )


def artefact(
    knots: JointSeries | None = None,
    samples: JointSeries | None = None,
    point_data: dict | None = None,
    envelope: Envelope = ENV,
) -> TrajectoryArtefact:
    knots = knots if knots is not None else series(5)
    n = knots.n
    course = np.array([-1] + [0] * (n - 2) + [1])[:n]
    task_index = np.where(course >= 0, np.arange(n), -1)
    return TrajectoryArtefact(
        envelope, NAMES, ("c-000", "c-001"), knots, course, task_index, samples, point_data or {}
    )


def assert_same_series(got: JointSeries | None, want: JointSeries | None):
    if want is None:
        assert got is None
        return
    for name in ("t", "q", "qd", "qdd"):
        g, w = getattr(got, name), getattr(want, name)
        if w is None:
            assert g is None, name
        else:
            assert g.dtype == np.float64 and g.shape == w.shape and g.tobytes() == w.tobytes(), name


def assert_same_artefact(got: TrajectoryArtefact, want: TrajectoryArtefact):
    assert got.envelope == want.envelope
    assert got.joint_names == want.joint_names
    assert got.course_ids == want.course_ids
    assert_same_series(got.knots, want.knots)
    assert_same_series(got.samples, want.samples)
    assert got.course.dtype == np.int32 and np.array_equal(got.course, want.course)
    assert got.task_index.dtype == np.int32 and np.array_equal(got.task_index, want.task_index)
    assert sorted(got.point_data) == sorted(want.point_data)
    for name, array in want.point_data.items():
        assert got.point_data[name].dtype == array.dtype
        np.testing.assert_array_equal(got.point_data[name], array)


def round_trip(tmp_path, art: TrajectoryArtefact) -> TrajectoryArtefact:
    path = tmp_path / "plan.mcap"
    write_trajectory(path, art)
    return read_trajectory(path, "plan", 1)


# --- data model ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "t, q",
    [
        ([0.0, 0.0], np.zeros((2, 1))),
        ([0.0, -1.0], np.zeros((2, 1))),
        ([], np.zeros((0, 1))),
        ([[0.0, 1.0]], np.zeros((2, 1))),
        ([0.0, 1.0], np.zeros((2,))),
        ([0.0, 1.0], np.zeros((3, 1))),
        ([0.0, 1.0], np.zeros((2, 0))),
        ([0.0, np.nan], np.zeros((2, 1))),
        ([0.0, 1.0], [[0.0], [np.inf]]),
        ([0.0, 1.0], [["a"], ["b"]]),
    ],
)
def test_joint_series_refuses_bad_arrays(t, q):
    with pytest.raises(ValueError):
        JointSeries(t, q)


def test_joint_series_refuses_mismatched_derivatives():
    with pytest.raises(ValueError, match="qd must have the shape of q"):
        JointSeries([0.0, 1.0], np.zeros((2, 2)), qd=np.zeros((2, 3)))


def test_joint_series_copies_and_freezes_arrays():
    q = np.zeros((2, 1))
    s = JointSeries([0, 1], q)
    q[0, 0] = 5.0
    assert s.q[0, 0] == 0.0 and s.t.dtype == np.float64
    with pytest.raises(ValueError):
        s.q[0, 0] = 1.0
    assert (s.n, s.J) == (2, 1)


@pytest.mark.parametrize(
    "change",
    [
        {"joint_names": NAMES[:-1]},
        {"joint_names": NAMES[:-1] + ("a1",)},
        {"joint_names": NAMES[:-1] + ("",)},
        {"course_ids": ("c", "c")},
        {"course": np.array([0, 0, 0, 0, 2])},
        {"course": np.array([0, 0, 0, 0, -2])},
        {"course": np.array([0.0, 0, 0, 0, 0])},
        {"course": np.array([0, 0, 0])},
        {"task_index": np.array([0, 1, 2, 3, -2])},
        {"task_index": np.array([0, 1, 2, 3, 2**31])},
        {"samples": JointSeries([0.0, 1.0], np.zeros((2, 3)))},
        {"point_data": {"x": [1, 2]}},
        {"envelope": ENV.to_dict()},
    ],
)
def test_artefact_refuses_inconsistent_fields(change):
    fields = dict(
        envelope=ENV,
        joint_names=NAMES,
        course_ids=("c", "d"),
        knots=series(5),
        course=np.zeros(5, dtype=int),
        task_index=np.arange(5),
    )
    fields.update(change)
    with pytest.raises(ValueError):
        TrajectoryArtefact(**fields)


# --- round trips --------------------------------------------------------------------------


BOTH = [(True, True), (True, False), (False, False), (False, True)]


@pytest.mark.parametrize("knot_derivatives", BOTH)
@pytest.mark.parametrize("sample_derivatives", [None] + BOTH)
def test_round_trip_with_and_without_samples_and_derivatives(tmp_path, knot_derivatives, sample_derivatives):
    samples = None
    if sample_derivatives is not None:
        qd, qdd = sample_derivatives
        samples = series(40, dt=0.0125, qd=qd, qdd=qdd, seed=1)
    art = artefact(series(6, qd=knot_derivatives[0], qdd=knot_derivatives[1]), samples)
    assert_same_artefact(round_trip(tmp_path, art), art)


def test_round_trip_point_data(tmp_path):
    point_data = {
        "branch": np.array([0, 1, 1, 1, 0], dtype=np.int8),
        "tcp_path": np.arange(15.0).reshape(5, 3),
        "empty": np.zeros((0, 4)),
        "label": np.array(["start", "end"]),
    }
    art = artefact(point_data=point_data)
    assert_same_artefact(round_trip(tmp_path, art), art)


def test_single_knot_round_trip(tmp_path):
    art = artefact(series(1))
    assert_same_artefact(round_trip(tmp_path, art), art)


float64s = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=25, deadline=None)
@given(
    q=hnp.arrays(np.float64, st.tuples(st.integers(1, 6), st.just(len(NAMES))), elements=float64s),
    steps=st.lists(st.floats(1e-6, 10.0), min_size=6, max_size=6),
    t0=st.floats(0.0, 1e3),
)
def test_random_values_round_trip_exactly(tmp_path_factory, q, steps, t0):
    n = q.shape[0]
    t = t0 + np.cumsum(steps[:n])
    knots = JointSeries(t, q, -q, q * 0.5)
    art = artefact(knots, samples=JointSeries(t, q[:, ::-1], q))
    assert_same_artefact(round_trip(tmp_path_factory.mktemp("rt"), art), art)


# --- determinism --------------------------------------------------------------------------


def test_same_artefact_gives_same_bytes(tmp_path):
    samples = series(30, dt=0.02, seed=3)
    point_data = {"b": np.arange(5), "a": np.ones(5)}
    write_trajectory(tmp_path / "a.mcap", artefact(samples=samples, point_data=point_data))
    reordered = dict(reversed(point_data.items()))
    write_trajectory(tmp_path / "b.mcap", artefact(samples=samples, point_data=reordered))
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()


def test_bytes_identical_across_processes(tmp_path):
    script = (
        "import sys, numpy as np\n"
        "from fpcell.io import Envelope, JointSeries, TrajectoryArtefact, write_trajectory\n"
        "env = Envelope.new('traj', (1, 0), {'plan': 'sha256:' + '2' * 64},"
        " {'b': 1, 'a': {'y': 2, 'x': 1}}, {})\n"
        "t = np.linspace(0, 2, 9)\n"
        "k = JointSeries(t, np.outer(t, np.arange(1, 4)))\n"
        "art = TrajectoryArtefact(env, ('j1', 'j2', 'j3'), ('c1',), k, np.zeros(9, int), np.arange(9),\n"
        "                         JointSeries(np.linspace(0, 2, 50), np.zeros((50, 3))), {'x': t})\n"
        "write_trajectory(sys.argv[1], art)\n"
    )
    for name, seed in (("a.mcap", "1"), ("b.mcap", "2")):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        subprocess.run([sys.executable, "-c", script, str(tmp_path / name)], check=True, env=env)
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()


# --- a normal ROS 2 MCAP ------------------------------------------------------------------


def test_standard_readers_see_ros2_messages(tmp_path):
    samples = series(20, dt=0.025, seed=2)
    art = artefact(samples=samples)
    path = tmp_path / "plan.mcap"
    write_trajectory(path, art)
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert summary.statistics.message_count == 1 + samples.n
        assert {s.name for s in summary.schemas.values()} == {JOINT_TRAJECTORY, "sensor_msgs/msg/JointState"}
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        decoded = list(reader.iter_decoded_messages())
        metadata = {m.name for m in reader.iter_metadata()}
        attachments = {a.name: a.media_type for a in reader.iter_attachments()}
    assert metadata == {"fpcell.envelope", "fpcell.trajectory"}
    assert attachments == {"fpcell.arrays.npz": "application/x-npz", "point_data.npz": "application/x-npz"}

    by_topic: dict[str, list] = {}
    for _, channel, message, ros in decoded:
        by_topic.setdefault(channel.topic, []).append((message, ros))
    (_, trajectory), = by_topic["/fpcell/trajectory"]
    assert tuple(trajectory.joint_names) == NAMES
    assert len(trajectory.points) == art.knots.n
    point = trajectory.points[2]
    assert list(point.positions) == art.knots.q[2].tolist()
    assert list(point.accelerations) == art.knots.qdd[2].tolist()
    assert point.time_from_start.sec * 10**9 + point.time_from_start.nanosec == round(art.knots.t[2] * 1e9)

    states = by_topic["/fpcell/joint_states"]
    assert len(states) == samples.n
    for i, (message, state) in enumerate(states):
        stamp = state.header.stamp.sec * 10**9 + state.header.stamp.nanosec
        assert stamp == message.log_time == message.publish_time == round(samples.t[i] * 1e9)
        assert message.sequence == i
        assert tuple(state.name) == NAMES
        assert list(state.position) == samples.q[i].tolist()
        assert list(state.velocity) == samples.qd[i].tolist()


def reference_mcap(art: TrajectoryArtefact, frame_id: str = "", states: int | None = None) -> bytes:
    """The file as mcap_ros2's Writer writes it message by message (the first `states` JointStates),
    its header naming fpcell (see ``with_fpcell_library``)."""
    stamps = [round(v * 1e9) for v in art.knots.t]
    metadata = {
        "fpcell.envelope": {"envelope": trajectory_mcap.dump_envelope(art.envelope)},
        "fpcell.trajectory": {"course_ids": trajectory_mcap.canonical_json(list(art.course_ids))},
    }
    arrays = {"knots.t": art.knots.t, "knots.course": art.course, "knots.task_index": art.task_index}
    if art.samples is not None:
        arrays["samples.t"] = art.samples.t
        if art.samples.qdd is not None:
            arrays["samples.qdd"] = art.samples.qdd
    digest = trajectory_mcap.digest_json(metadata).encode()
    out = io.BytesIO()
    writer = Writer(out, chunk_size=trajectory_mcap._CHUNK_SIZE)
    for name, record in metadata.items():
        writer.add_metadata(name, record)
    writer.add_attachment(0, 0, "fpcell.arrays.npz", "application/x-npz", pack_npz(arrays, {"metadata.sha256": digest}))
    writer.add_attachment(0, 0, "point_data.npz", "application/x-npz", pack_npz(art.point_data))

    def row(values, i):
        return [] if values is None else values[i].tolist()

    def time(ns):
        return {"sec": ns // 10**9, "nanosec": ns % 10**9}

    k = art.knots
    points = [
        {"positions": row(k.q, i), "velocities": row(k.qd, i), "accelerations": row(k.qdd, i), "effort": [],
         "time_from_start": time(stamp)}
        for i, stamp in enumerate(stamps)
    ]
    schema = writer.register_msgdef(JOINT_TRAJECTORY, JOINT_TRAJECTORY_MSGDEF)
    trajectory = {"header": {"stamp": time(0), "frame_id": ""}, "joint_names": list(NAMES), "points": points}
    writer.write_message("/fpcell/trajectory", schema, trajectory, log_time=stamps[0], publish_time=stamps[0])
    schema = writer.register_msgdef("sensor_msgs/msg/JointState", JOINT_STATE_MSGDEF)
    s = art.samples if art.samples is not None else k
    for i, stamp in enumerate([round(v * 1e9) for v in s.t][:states]):
        state = {"header": {"stamp": time(stamp), "frame_id": frame_id}, "name": list(NAMES),
                 "position": row(s.q, i), "velocity": row(s.qd, i), "effort": []}
        writer.write_message("/fpcell/joint_states", schema, state, log_time=stamp, publish_time=stamp, sequence=i)
    writer.finish()
    return with_fpcell_library(out.getvalue())


def with_fpcell_library(data: bytes) -> bytes:
    """An MCAP file written again record by record by the mcap library's Writer (mcap_ros2's
    Writer is one over it, with the same settings), its header's library field fpcell's."""
    out = io.BytesIO()
    writer = McapWriter(out, chunk_size=trajectory_mcap._CHUNK_SIZE, compression=CompressionType.ZSTD)
    writer.start(profile="ros2", library=producer())
    for record in StreamReader(io.BytesIO(data)).records:
        if isinstance(record, DataEnd):
            break
        if isinstance(record, Metadata):
            writer.add_metadata(record.name, record.metadata)
        elif isinstance(record, Attachment):
            writer.add_attachment(record.log_time, record.create_time, record.name, record.media_type, record.data)
        elif isinstance(record, Schema):
            assert writer.register_schema(record.name, record.encoding, record.data) == record.id
        elif isinstance(record, Channel):
            assert writer.register_channel(record.topic, record.message_encoding, record.schema_id, record.metadata) == record.id
        elif isinstance(record, Message):
            writer.add_message(record.channel_id, record.log_time, record.data, record.publish_time, record.sequence)
    writer.finish()
    return out.getvalue()


@pytest.mark.parametrize("chunk_size", [1 << 20, 3000])
@pytest.mark.parametrize("n_knots, n_samples, qd", [(5, None, True), (6, 200, True), (6, 200, False), (90, 120, True)])
def test_bytes_are_what_the_ros2_writer_writes(tmp_path, monkeypatch, chunk_size, n_knots, n_samples, qd):
    """Bulk-written JointStates, chunks, indexes and summary equal mcap_ros2's message by message
    (a small chunk size gives many chunks, and a trajectory message larger than a chunk)."""
    monkeypatch.setattr(trajectory_mcap, "_CHUNK_SIZE", chunk_size)
    samples = None if n_samples is None else series(n_samples, dt=0.001, qd=qd, seed=4)
    art = artefact(series(n_knots, qd=qd), samples)
    path = tmp_path / "plan.mcap"
    write_trajectory(path, art)
    assert path.read_bytes() == reference_mcap(art)
    assert_same_artefact(read_trajectory(path, "plan", 1), art)


def test_without_samples_joint_states_follow_the_knots(tmp_path):
    art = artefact(series(4))
    path = tmp_path / "plan.mcap"
    write_trajectory(path, art)
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        states = [ros for _, _, _, ros in reader.iter_decoded_messages(topics=["/fpcell/joint_states"])]
    assert [list(s.position) for s in states] == art.knots.q.tolist()


def test_schemas_carry_ros2_time_and_all_nested_types():
    for text in (JOINT_TRAJECTORY_MSGDEF, JOINT_STATE_MSGDEF):
        assert "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id" in text
        assert "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec" in text
    assert "MSG: trajectory_msgs/JointTrajectoryPoint\n" in JOINT_TRAJECTORY_MSGDEF
    assert "MSG: builtin_interfaces/Duration\nint32 sec\nuint32 nanosec" in JOINT_TRAJECTORY_MSGDEF


# --- refusals -----------------------------------------------------------------------------


def one_line_artefact_error(path, kind="plan", major=1) -> str:
    with pytest.raises(ArtefactError) as info:
        read_trajectory(path, kind, major)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: ")
    return message


def test_refuses_other_kind(tmp_path):
    path = tmp_path / "plan.mcap"
    write_trajectory(path, artefact())
    assert one_line_artefact_error(path, kind="traj") == f"{path}: is a 'plan' artefact, expected 'traj'"


def test_refuses_newer_major_accepts_older_minor(tmp_path):
    path = tmp_path / "plan.mcap"
    write_trajectory(path, artefact(envelope=Envelope.new("plan", (2, 0), {}, {}, {})))
    assert "schema 2.0 is newer than this fpcell reads (1.x); upgrade fpcell" in one_line_artefact_error(path)
    write_trajectory(path, artefact(envelope=Envelope.new("plan", (1, 0), {}, {}, {})))
    assert read_trajectory(path, "plan", 1).envelope.schema == (1, 0)


@pytest.fixture(scope="module")
def whole_file(tmp_path_factory) -> bytes:
    path = tmp_path_factory.mktemp("whole") / "plan.mcap"
    write_trajectory(path, artefact(samples=series(10, dt=0.05), point_data={"b": np.arange(5)}))
    return path.read_bytes()


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_refuses_truncated_file(tmp_path_factory, whole_file, data):
    cut = data.draw(st.integers(0, len(whole_file) - 1))
    path = tmp_path_factory.mktemp("cut") / "plan.mcap"
    path.write_bytes(whole_file[:cut])
    assert "(truncated or corrupt)" in one_line_artefact_error(path)


def chunk_data_range(data: bytes) -> range:
    (chunk,) = make_reader(io.BytesIO(data)).get_summary().chunk_indexes
    end = chunk.chunk_start_offset + chunk.chunk_length
    return range(end - chunk.compressed_size, end)


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_refuses_any_corrupted_byte_in_the_message_chunk(tmp_path_factory, whole_file, data):
    index = data.draw(st.sampled_from(chunk_data_range(whole_file)))
    corrupt = bytearray(whole_file)
    corrupt[index] ^= data.draw(st.integers(1, 255))
    path = tmp_path_factory.mktemp("flip") / "plan.mcap"
    path.write_bytes(bytes(corrupt))
    one_line_artefact_error(path)


@pytest.mark.parametrize("old, new", [(b'"cycle_time_s":12.5', b'"cycle_time_s":12.6'), (b"c-001", b"c-002")])
def test_refuses_corrupted_metadata(tmp_path, whole_file, old, new):
    assert whole_file.count(old) == 1
    path = tmp_path / "plan.mcap"
    path.write_bytes(whole_file.replace(old, new))
    assert "metadata records are corrupt" in one_line_artefact_error(path)


def test_refuses_message_stamps_that_disagree_with_stored_times(tmp_path, monkeypatch):
    stamps = trajectory_mcap._stamps
    monkeypatch.setattr(trajectory_mcap, "_stamps", lambda t: stamps(t) + 1)
    path = tmp_path / "plan.mcap"
    write_trajectory(path, artefact())
    monkeypatch.undo()
    assert "knot time stamps do not match the stored times" in one_line_artefact_error(path)


@settings(max_examples=30, deadline=None)
@given(garbage=st.binary(max_size=200))
def test_refuses_garbage(tmp_path_factory, garbage):
    path = tmp_path_factory.mktemp("junk") / "plan.mcap"
    path.write_bytes(garbage)
    assert "not a valid MCAP file" in one_line_artefact_error(path)


def test_refuses_an_npz_artefact(tmp_path):
    path = tmp_path / "graph.npz"
    write_npz(path, ENV, {"a": np.zeros(2)})
    assert "not a valid MCAP file" in one_line_artefact_error(path)


def test_refuses_foreign_mcap_without_envelope(tmp_path):
    path = tmp_path / "other.mcap"
    with open(path, "wb") as f:
        writer = Writer(f)
        schema = writer.register_msgdef(JOINT_TRAJECTORY, JOINT_TRAJECTORY_MSGDEF)
        writer.write_message("/traj", schema, {"joint_names": ["a"]}, log_time=0)
        writer.finish()
    assert "expected one metadata 'fpcell.envelope', found 0" in one_line_artefact_error(path)


def test_refuses_joint_states_with_other_joint_order(tmp_path, monkeypatch):
    layout = trajectory_mcap._joint_state_layout
    monkeypatch.setattr(trajectory_mcap, "_joint_state_layout", lambda names, *a: layout(names[::-1], *a))
    path = tmp_path / "plan.mcap"
    write_trajectory(path, artefact(samples=series(4)))
    monkeypatch.undo()
    assert "joint names on /fpcell/joint_states differ" in one_line_artefact_error(path)


def test_refuses_joint_states_of_another_layout(tmp_path):
    art = artefact(samples=series(4))
    path = tmp_path / "plan.mcap"
    path.write_bytes(reference_mcap(art, frame_id="base"))
    assert "messages on /fpcell/joint_states are not JointStates" in one_line_artefact_error(path)


def test_refuses_missing_joint_states(tmp_path):
    art = artefact(samples=series(4))
    path = tmp_path / "plan.mcap"
    path.write_bytes(reference_mcap(art, states=3))
    assert "3 messages on /fpcell/joint_states for 4 samples" in one_line_artefact_error(path)


def test_missing_file_is_a_usage_error(tmp_path):
    with pytest.raises(UsageError, match="missing.mcap: no such file"):
        read_trajectory(tmp_path / "missing.mcap", "plan", 1)


def test_negative_times_are_refused_and_nothing_is_written(tmp_path):
    art = artefact(knots=series(5, t0=-1.0))
    with pytest.raises(ValueError, match=">= 0 s"):
        write_trajectory(tmp_path / "plan.mcap", art)
    assert os.listdir(tmp_path) == []


def test_failed_write_keeps_existing_output(tmp_path):
    path = tmp_path / "plan.mcap"
    write_trajectory(path, artefact())
    before = path.read_bytes()
    with pytest.raises(ValueError, match="Python objects"):
        write_trajectory(path, artefact(point_data={"o": np.array([object()])}))
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["plan.mcap"]


def test_failure_while_writing_leaves_no_file(tmp_path, monkeypatch):
    def fail(*args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(UsageError, match="plan.mcap: cannot write: No space left on device"):
        write_trajectory(tmp_path / "plan.mcap", artefact())
    assert os.listdir(tmp_path) == []


def test_dash_round_trip_through_stdout_and_stdin(capsysbinary, monkeypatch):
    art = artefact(samples=series(8, dt=0.05))
    write_trajectory("-", art)
    data = capsysbinary.readouterr().out
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data)))
    assert_same_artefact(read_trajectory("-", "plan", 1), art)


def test_stdin_errors_name_stdin(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"\x89MCAP0\r\nshort")))
    with pytest.raises(ArtefactError, match="^<stdin>: not a valid MCAP file"):
        read_trajectory("-", "plan", 1)


def resaved(path, out, order: str, **writer_options) -> None:
    """Copy an fpcell MCAP file record by record with the mcap library's own Writer, as other
    tools re-save files: messages in ``order`` ("log time": sorted by log time, the trajectory
    after the first JointState; "reversed"), with the writer's options (chunking, compression)."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        messages = [(channel.topic, message) for _, channel, message in reader.iter_messages()]
        metadata = list(reader.iter_metadata())
        attachments = list(reader.iter_attachments())
    if order == "log time":
        trajectory = [m for m in messages if m[0] == "/fpcell/trajectory"]
        states = [m for m in messages if m[0] != "/fpcell/trajectory"]
        messages = states[:1] + trajectory + states[1:]  # both at t = 0, the other way round
    else:
        messages = messages[::-1]
    with open(out, "wb") as f:
        writer = McapWriter(f, **writer_options)
        writer.start(profile="ros2", library="another tool")
        schema_ids = {s.id: writer.register_schema(s.name, s.encoding, s.data) for s in summary.schemas.values()}
        channel_ids = {c.topic: writer.register_channel(c.topic, c.message_encoding, schema_ids[c.schema_id])
                       for c in summary.channels.values()}
        for topic, m in messages:
            writer.add_message(channel_ids[topic], m.log_time, m.data, m.publish_time, m.sequence)
        for a in attachments:
            writer.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        for m in metadata:
            writer.add_metadata(m.name, m.metadata)
        writer.finish()


@pytest.mark.parametrize("order, options", [
    ("log time", {}),  # chunked, zstd: the library's defaults
    ("log time", {"use_chunking": False}),
    ("reversed", {"compression": CompressionType.LZ4, "chunk_size": 4096}),
    ("reversed", {"compression": CompressionType.NONE, "chunk_size": 1 << 20}),
])
def test_a_file_other_tools_resave_still_reads(tmp_path, order, options):
    art = artefact(samples=series(300, dt=0.01, seed=3))
    write_trajectory(tmp_path / "a.mcap", art)
    resaved(tmp_path / "a.mcap", tmp_path / "b.mcap", order, **options)
    assert (tmp_path / "b.mcap").read_bytes() != (tmp_path / "a.mcap").read_bytes()
    assert_same_artefact(read_trajectory(tmp_path / "b.mcap", "plan", 1), art)
