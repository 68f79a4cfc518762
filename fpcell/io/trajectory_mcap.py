"""Trajectory artefacts as ROS 2 MCAP files (open in Foxglove or ros2 bag tools).

Layout of a file:

- topic ``/fpcell/trajectory``: one ``trajectory_msgs/msg/JointTrajectory`` with every knot
  (positions; velocities and accelerations if given, else empty; time_from_start = t).
- topic ``/fpcell/joint_states``: one ``sensor_msgs/msg/JointState`` per dense sample, or per
  knot if there are no samples (position, velocity if given; header stamp = log time = t).
- metadata ``fpcell.envelope``: key ``envelope``, the envelope as canonical JSON.
- metadata ``fpcell.trajectory``: key ``course_ids``, a JSON list.
- attachment ``fpcell.arrays.npz``: what ROS messages cannot hold exactly: float64 times
  ``knots.t`` and ``samples.t`` (ROS stamps are whole nanoseconds), ``knots.course``,
  ``knots.task_index`` and, if given, ``samples.qdd`` (JointState has no accelerations);
  and a member ``metadata.sha256``, the digest of the two metadata records, which MCAP
  itself does not checksum (chunks and the zip members of attachments are checksummed).
- attachment ``point_data.npz``: the artefact's point_data arrays.

Times must be >= 0 s. Joint values are float64 in the messages and round-trip exactly.
The file is deterministic: times come from t, attachments carry zero timestamps, chunking and
compression are fixed, and every record is fpcell's own encoding (the header's library field
names fpcell, not a dependency), so the same artefact gives the same bytes with the locked
``zstandard`` (its compressor makes the chunk bytes).
"""

import io
import json
import os
import struct
import zlib

import numpy as np
import zstandard
from mcap.data_stream import ReadDataStream, RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Attachment, AttachmentIndex, Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, Message,
    Metadata, MetadataIndex, Schema, Statistics, SummaryOffset,
)
from mcap.stream_reader import get_chunk_data_stream
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import MCAP0_MAGIC
from mcap_ros2.decoder import DecoderFactory

from fpcell.core.digest import canonical_json, digest_bytes, digest_json
from fpcell.core.errors import ArtefactError
from fpcell.io.atomic import display_name, read_input_bytes, write_bytes_atomic
from fpcell.io.envelope import dump_envelope, load_envelope, producer
from fpcell.io.npz import pack_npz, unpack_npz
from fpcell.io.ros2_msgs import JOINT_STATE, JOINT_STATE_MSGDEF, JOINT_TRAJECTORY, JOINT_TRAJECTORY_MSGDEF
from fpcell.io.trajectory import JointSeries, TrajectoryArtefact

TRAJECTORY_TOPIC = "/fpcell/trajectory"
JOINT_STATES_TOPIC = "/fpcell/joint_states"
ENVELOPE_METADATA = "fpcell.envelope"
LAYOUT_METADATA = "fpcell.trajectory"
ARRAYS_ATTACHMENT = "fpcell.arrays.npz"
POINT_DATA_ATTACHMENT = "point_data.npz"
METADATA_DIGEST = "metadata.sha256"
_NPZ_MEDIA_TYPE = "application/x-npz"
_CHUNK_SIZE = 1 << 20
_NS = 10**9
_CDR_LE = b"\x00\x01\x00\x00"  # CDR encapsulation header: little-endian plain CDR
_MESSAGE_HEAD = struct.Struct("<BQHIQQ")  # opcode, length, channel id, sequence, log and publish time


def write_trajectory(path: str | os.PathLike, art: TrajectoryArtefact) -> None:
    """Atomically write `art` as an MCAP file at `path` ("-" = stdout).

    ValueError if a time is negative or point_data holds a bad name or an object array;
    nothing is written then.
    """
    write_bytes_atomic(path, _encode(art))


def read_trajectory(path: str | os.PathLike, kind: str, major: int) -> TrajectoryArtefact:
    """Read a trajectory MCAP file ("-" = stdin), checking its envelope against `kind`, `major`.

    ArtefactError (one line naming the file) for another kind, another major schema version,
    a file that is not MCAP, truncated, corrupt or lacks the fpcell records; UsageError if the
    file cannot be read.
    """
    return read_trajectory_digested(path, kind, major)[0]


def read_trajectory_digested(path: str | os.PathLike, kind: str, major: int) -> tuple[TrajectoryArtefact, str]:
    """``read_trajectory`` and the digest of the bytes read (one read, so stdin works too)."""
    data = read_input_bytes(path)
    return _decode(data, kind, major, display_name(path)), digest_bytes(data)


def _encode(art: TrajectoryArtefact) -> bytes:
    knots, samples = art.knots, art.samples
    arrays = {"knots.t": knots.t, "knots.course": art.course, "knots.task_index": art.task_index}
    if samples is not None:
        arrays["samples.t"] = samples.t
        if samples.qdd is not None:
            arrays["samples.qdd"] = samples.qdd
    metadata = {
        ENVELOPE_METADATA: {"envelope": dump_envelope(art.envelope)},
        LAYOUT_METADATA: {"course_ids": canonical_json(list(art.course_ids))},
    }
    arrays_npz = pack_npz(arrays, {METADATA_DIGEST: digest_json(metadata).encode()})
    point_data_npz = pack_npz(art.point_data)
    states = samples if samples is not None else knots
    if knots.t[0] < 0 or states.t[0] < 0:
        raise ValueError("trajectory times must be >= 0 s to be MCAP log times")
    knot_stamps = _stamps(knots.t).tolist()
    names = list(art.joint_names)

    writer = _McapWriter(_CHUNK_SIZE)
    for record_name, record in metadata.items():
        writer.add_metadata(record_name, record)
    writer.add_attachment(ARRAYS_ATTACHMENT, arrays_npz)
    writer.add_attachment(POINT_DATA_ATTACHMENT, point_data_npz)

    channel = writer.add_channel(TRAJECTORY_TOPIC, writer.add_schema(JOINT_TRAJECTORY, JOINT_TRAJECTORY_MSGDEF))
    writer.add_message(channel, knot_stamps[0], _joint_trajectory_cdr(names, knots, knot_stamps))

    channel = writer.add_channel(JOINT_STATES_TOPIC, writer.add_schema(JOINT_STATE, JOINT_STATE_MSGDEF))
    dtype, template, _ = _joint_state_layout(names, states.qd is not None, channel)
    stamps = _stamps(states.t)
    records = np.tile(template, (states.n, 1))
    fields = records.view(dtype)[:, 0]
    fields["sequence"] = np.arange(states.n)
    fields["log_time"] = fields["publish_time"] = stamps
    fields["sec"], fields["nanosec"] = np.divmod(stamps, _NS)
    fields["position"] = states.q
    if states.qd is not None:
        fields["velocity"] = states.qd
    writer.add_message_records(channel, records, stamps)
    return writer.finish()


class _McapWriter:
    """MCAP bytes laid out as ``mcap_ros2.writer.Writer`` lays them out (ros2 profile, zstd
    chunks of `chunk_size`, CRCs, message indexes, full summary), with messages in bulk; the
    header's library field names fpcell and its version, so no dependency's version is in the bytes."""

    def __init__(self, chunk_size: int):
        self._chunk_size = chunk_size
        self._parts: list[bytes] = []
        self._offset = 0
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._indexes: dict[int, list] = {Opcode.CHUNK_INDEX: [], Opcode.ATTACHMENT_INDEX: [], Opcode.METADATA_INDEX: []}
        self._message_counts: dict[int, int] = {}
        self._times: list[int] = []  # first and last log time of every chunk
        self._new_chunk()
        self._write(MCAP0_MAGIC)
        self._write(_record(Header(profile="ros2", library=producer())))

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        offset = self._write(_record(Metadata(name=name, metadata=data)))
        self._indexes[Opcode.METADATA_INDEX].append(MetadataIndex(offset=offset, length=self._offset - offset, name=name))

    def add_attachment(self, name: str, data: bytes) -> None:
        """An attachment with zero create and log times."""
        attachment = Attachment(create_time=0, log_time=0, name=name, media_type=_NPZ_MEDIA_TYPE, data=data)
        offset = self._write(_record(attachment))
        index = AttachmentIndex(
            offset=offset, length=self._offset - offset, log_time=0, create_time=0, data_size=len(data),
            name=name, media_type=_NPZ_MEDIA_TYPE,
        )
        self._indexes[Opcode.ATTACHMENT_INDEX].append(index)

    def add_schema(self, name: str, msgdef: str) -> int:
        schema = Schema(id=len(self._schemas) + 1, data=msgdef.encode(), encoding=SchemaEncoding.ROS2, name=name)
        self._schemas.append(schema)
        self._add_to_chunk(_record(schema))
        return schema.id

    def add_channel(self, topic: str, schema_id: int) -> int:
        channel = Channel(
            id=len(self._channels) + 1, topic=topic, message_encoding=MessageEncoding.CDR, metadata={}, schema_id=schema_id
        )
        self._channels.append(channel)
        self._add_to_chunk(_record(channel))
        return channel.id

    def add_message(self, channel_id: int, log_time: int, data: bytes) -> None:
        record = _MESSAGE_HEAD.pack(Opcode.MESSAGE, 22 + len(data), channel_id, 0, log_time, log_time) + data
        self._add_to_chunk(record, channel_id, np.array([log_time]), np.zeros(1, np.int64))

    def add_message_records(self, channel_id: int, records: np.ndarray, log_times: np.ndarray) -> None:
        """Message records (n, size) uint8 of one channel, each a whole MCAP Message record."""
        size = records.shape[1]
        start = 0
        while start < len(records):
            # the library closes a chunk after the first message that takes it past chunk_size
            stop = start + max(1, (self._chunk_size - self._chunk_bytes) // size + 1)
            part = records[start:stop]
            self._add_to_chunk(part.tobytes(), channel_id, log_times[start:stop], size * np.arange(len(part)))
            start = stop

    def finish(self) -> bytes:
        self._end_chunk()
        self._write(_record(DataEnd(data_section_crc=0)))  # as mcap_ros2 writes: chunks carry the CRCs
        statistics = Statistics(
            message_count=sum(self._message_counts.values()),
            schema_count=len(self._schemas),
            channel_count=len(self._channels),
            attachment_count=len(self._indexes[Opcode.ATTACHMENT_INDEX]),
            metadata_count=len(self._indexes[Opcode.METADATA_INDEX]),
            chunk_count=len(self._indexes[Opcode.CHUNK_INDEX]),
            message_start_time=min(self._times),
            message_end_time=max(self._times),
            channel_message_counts=self._message_counts,
        )
        groups = {Opcode.SCHEMA: self._schemas, Opcode.CHANNEL: self._channels, Opcode.STATISTICS: [statistics]}
        groups.update(self._indexes)
        summary_start = self._offset
        summary = b""
        offsets = []
        for opcode, records in groups.items():
            group = b"".join(_record(r) for r in records)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + len(summary), group_length=len(group)))
            summary += group
        offsets_start = summary_start + len(summary)
        summary += b"".join(_record(o) for o in offsets)
        footer_head = struct.pack("<BQQQ", Opcode.FOOTER, 20, summary_start, offsets_start)
        crc = zlib.crc32(footer_head, zlib.crc32(summary))
        self._parts += [summary, _record(Footer(summary_start=summary_start, summary_offset_start=offsets_start, summary_crc=crc)), MCAP0_MAGIC]
        return b"".join(self._parts)

    def _write(self, data: bytes) -> int:
        """Append `data` to the data section; its offset."""
        offset = self._offset
        self._parts.append(data)
        self._offset += len(data)
        return offset

    def _new_chunk(self) -> None:
        self._chunk: list[bytes] = []
        self._chunk_bytes = 0
        self._chunk_index: dict[int, list[np.ndarray]] = {}

    def _add_to_chunk(self, records: bytes, channel_id: int | None = None, log_times=None, offsets=None) -> None:
        """Chunk records; messages of `channel_id` at `log_times` and `offsets` within `records`."""
        if channel_id is not None:
            entries = np.stack([log_times, offsets + self._chunk_bytes], axis=1).astype("<u8")
            self._chunk_index.setdefault(channel_id, []).append(entries)
            self._message_counts[channel_id] = self._message_counts.get(channel_id, 0) + len(entries)
        self._chunk.append(records)
        self._chunk_bytes += len(records)
        if self._chunk_index and self._chunk_bytes > self._chunk_size:
            self._end_chunk()

    def _end_chunk(self) -> None:
        if not self._chunk_index:
            return
        data = b"".join(self._chunk)
        entries = {channel_id: np.concatenate(e) for channel_id, e in self._chunk_index.items()}
        times = np.concatenate(list(entries.values()))[:, 0]
        first, last = int(times.min()), int(times.max())
        self._times += [first, last]
        compressed = zstandard.compress(data)
        chunk = Chunk(
            compression="zstd", data=compressed, message_end_time=last, message_start_time=first,
            uncompressed_crc=zlib.crc32(data), uncompressed_size=len(data),
        )
        start = self._write(_record(chunk))
        index_start = self._offset
        index_offsets = {}
        for channel_id, e in entries.items():
            head = struct.pack("<BQHI", Opcode.MESSAGE_INDEX, 6 + e.nbytes, channel_id, e.nbytes)
            index_offsets[channel_id] = self._write(head + e.tobytes())
        self._indexes[Opcode.CHUNK_INDEX].append(
            ChunkIndex(
                chunk_length=index_start - start, chunk_start_offset=start, compression="zstd",
                compressed_size=len(compressed), message_end_time=last, message_index_length=self._offset - index_start,
                message_index_offsets=index_offsets, message_start_time=first, uncompressed_size=len(data),
            )
        )
        self._new_chunk()


def _record(record) -> bytes:
    builder = RecordBuilder()
    record.write(builder)
    return builder.end()


def _joint_state_layout(names: list[str], velocity: bool, channel_id: int):
    """The MCAP Message records of JointState messages naming `names` (frame_id and effort
    empty, velocity empty unless `velocity`) as ROS 2 CDR writes them: all of one size.

    Returns the record dtype (fields sequence, log_time, publish_time, sec, nanosec,
    position and, with `velocity`, velocity), the record's bytes with those fields zero
    (uint8 array) and the slice of the joint names in it.
    """
    cdr = _Cdr()
    put = cdr.put
    J = len(names)
    stamp = put(bytes(8), 4)
    cdr.string("")  # frame_id
    names_start = cdr.strings(names)
    names_slice = slice(names_start, _MESSAGE_HEAD.size + len(cdr.data))
    put(struct.pack("<I", J), 4)
    fields = [("sec", "<i4", stamp), ("nanosec", "<u4", stamp + 4), ("position", ("<f8", (J,)), put(bytes(8 * J), 8))]
    put(struct.pack("<I", J if velocity else 0), 4)
    if velocity:
        fields.append(("velocity", ("<f8", (J,)), put(bytes(8 * J), 8)))
    put(struct.pack("<I", 0), 4)  # effort
    head = _MESSAGE_HEAD.pack(Opcode.MESSAGE, 22 + len(cdr.data), channel_id, 0, 0, 0)
    fields = [("sequence", "<u4", 11), ("log_time", "<u8", 15), ("publish_time", "<u8", 23)] + fields
    labels, formats, offsets = zip(*fields)
    dtype = np.dtype({"names": labels, "formats": formats, "offsets": offsets, "itemsize": len(head) + len(cdr.data)})
    return dtype, np.frombuffer(head + bytes(cdr.data), np.uint8), names_slice


def _joint_trajectory_cdr(names: list[str], knots: JointSeries, stamps: list[int]) -> bytes:
    """The CDR of one JointTrajectory message: header stamp 0 and frame_id "", `names`, and a
    point per knot (positions; velocities and accelerations if given, else empty; no effort;
    time_from_start = `stamps` in ns)."""
    cdr = _Cdr()
    cdr.put(bytes(8), 4)  # header stamp: sec, nanosec
    cdr.string("")
    cdr.strings(names)
    cdr.put(struct.pack("<I", len(stamps)), 4)
    for i, stamp in enumerate(stamps):
        for values in (knots.q, knots.qd, knots.qdd, None):
            cdr.float64s(() if values is None else values[i])
        cdr.put(struct.pack("<iI", *divmod(stamp, _NS)), 4)
    return bytes(cdr.data)


class _Cdr:
    """Plain little-endian CDR as ROS 2 writes it: the encapsulation header, then each value
    aligned to its size, counted from after the header."""

    def __init__(self):
        self.data = bytearray(_CDR_LE)

    def put(self, data: bytes, align: int) -> int:
        """Append `data` aligned to `align` bytes; the offset of `data` in the message record
        (the MCAP Message head included)."""
        self.data.extend(bytes(-(len(self.data) - len(_CDR_LE)) % align))
        self.data.extend(data)
        return _MESSAGE_HEAD.size + len(self.data) - len(data)

    def string(self, text: str) -> None:
        encoded = text.encode() + b"\0"
        self.put(struct.pack("<I", len(encoded)) + encoded, 4)

    def strings(self, texts: list[str]) -> int:
        """A string sequence; the record offset of its length field."""
        start = self.put(struct.pack("<I", len(texts)), 4)
        for text in texts:
            self.string(text)
        return start

    def float64s(self, values) -> None:
        """A float64 sequence (no alignment padding when empty, as ROS 2 writes it)."""
        values = np.asarray(values, "<f8")
        self.put(struct.pack("<I", len(values)), 4)
        if len(values):
            self.put(values.tobytes(), 8)


def _decode(data: bytes, kind: str, major: int, name: str) -> TrajectoryArtefact:
    schemas, channels, metadata, attachments, messages, state_records = _scan_with_states(data, name)
    envelope_record = _one(metadata, ENVELOPE_METADATA, "metadata", name)
    if "envelope" not in envelope_record:
        raise _bad(name, f"metadata {ENVELOPE_METADATA!r} has no 'envelope' entry")
    envelope = load_envelope(envelope_record["envelope"], kind, major, name)

    layout = _one(metadata, LAYOUT_METADATA, "metadata", name)
    arrays, extra = unpack_npz(
        _one(attachments, ARRAYS_ATTACHMENT, "attachment", name), f"{name}: {ARRAYS_ATTACHMENT}"
    )
    digest = digest_json({ENVELOPE_METADATA: envelope_record, LAYOUT_METADATA: layout})
    if extra.get(METADATA_DIGEST) != digest.encode():
        raise _bad(name, "metadata records are corrupt (digest mismatch)")
    for key in ("knots.t", "knots.course", "knots.task_index"):
        if key not in arrays:
            raise _bad(name, f"{ARRAYS_ATTACHMENT} has no {key!r}")
    try:
        course_ids = json.loads(layout.get("course_ids", ""))
    except ValueError:
        raise _bad(name, f"metadata {LAYOUT_METADATA!r} has no valid 'course_ids'") from None
    if not isinstance(course_ids, list):
        raise _bad(name, "course_ids is not a list")
    point_data, _ = unpack_npz(
        _one(attachments, POINT_DATA_ATTACHMENT, "attachment", name), f"{name}: {POINT_DATA_ATTACHMENT}"
    )

    channel = _channel(schemas, channels, TRAJECTORY_TOPIC, JOINT_TRAJECTORY, name)
    trajectories = [m for m in messages if m.channel_id == channel.id]
    if len(trajectories) != 1:
        raise _bad(name, f"expected one message on {TRAJECTORY_TOPIC}, found {len(trajectories)}")
    try:
        trajectory = DecoderFactory().decoder_for(channel.message_encoding, schemas[channel.schema_id])(
            trajectories[0].data
        )
    except Exception as exc:  # CDR decoding of bad bytes raises many types
        raise _bad(name, f"cannot decode {TRAJECTORY_TOPIC}: {exc}") from None
    joint_names = tuple(trajectory.joint_names)
    try:
        knots = _knots(trajectory.points, arrays, len(joint_names), name)
        samples = None
        if "samples.t" in arrays:
            channel = _channel(schemas, channels, JOINT_STATES_TOPIC, JOINT_STATE, name)
            samples = _samples(state_records, channel.id, joint_names, arrays, name)
        return TrajectoryArtefact(
            envelope, joint_names, tuple(course_ids), knots,
            arrays["knots.course"], arrays["knots.task_index"], samples, point_data,
        )
    except ValueError as exc:  # the data model's checks
        raise _bad(name, str(exc)) from None


def _knots(points: list, arrays: dict[str, np.ndarray], J: int, name: str) -> JointSeries:
    """Knots from JointTrajectoryPoint messages and the exact times in `arrays`."""
    knots = JointSeries(
        arrays["knots.t"],
        _matrix([p.positions for p in points], J, "positions", name, required=True),
        _matrix([p.velocities for p in points], J, "velocities", name),
        _matrix([p.accelerations for p in points], J, "accelerations", name),
    )
    stamps = np.array([p.time_from_start.sec * _NS + p.time_from_start.nanosec for p in points], np.int64)
    _check_stamps(stamps, knots.t, "knot", name)
    return knots


def _samples(records: list[np.ndarray], channel_id: int, joint_names: tuple[str, ...], arrays, name: str):
    """Dense samples from JointState message records (arrays of whole MCAP Message records,
    parsed in bulk; taken in stamp order) and the exact times (and qdd) in `arrays`."""
    t = arrays["samples.t"]
    count = sum(len(r) for r in records)
    if count != len(t):
        raise _bad(name, f"{count} messages on {JOINT_STATES_TOPIC} for {len(t)} samples")
    size = {r.shape[1] for r in records}
    layouts = [_joint_state_layout(list(joint_names), velocity, channel_id) for velocity in (False, True)]
    layouts = [layout for layout in layouts if {layout[0].itemsize} == size]
    if not layouts:
        raise _bad(name, f"messages on {JOINT_STATES_TOPIC} are not JointStates of {TRAJECTORY_TOPIC}'s joints")
    (dtype, template, names), = layouts
    records = np.concatenate(records)
    if not np.array_equal(records[:, names], np.broadcast_to(template[names], (count, len(template[names])))):
        raise _bad(name, f"joint names on {JOINT_STATES_TOPIC} differ from {TRAJECTORY_TOPIC}")
    fixed = np.ones(dtype.itemsize, bool)
    for field, (field_dtype, offset) in dtype.fields.items():
        fixed[offset : offset + field_dtype.itemsize] = False
    edges = np.flatnonzero(np.diff(np.concatenate([[False], fixed, [False]]).astype(np.int8)))
    for start, stop in zip(edges[::2], edges[1::2]):
        if not (records[:, start:stop] == template[start:stop]).all():
            raise _bad(name, f"messages on {JOINT_STATES_TOPIC} are not JointStates of {TRAJECTORY_TOPIC}'s joints")
    fields = records.view(dtype)[:, 0]
    stamps = fields["sec"].astype(np.int64) * _NS + fields["nanosec"]
    order = np.argsort(stamps, kind="stable")  # a file re-saved by other tools may hold them in another order
    fields, stamps = fields[order], stamps[order]
    samples = JointSeries(t, fields["position"], fields["velocity"] if "velocity" in dtype.names else None, arrays.get("samples.qdd"))
    _check_stamps(stamps, t, "sample", name)
    return samples


def _scan(data: bytes, name: str):
    """``_scan_with_states`` without the JointState records (fp-info reads the metadata)."""
    return _scan_with_states(data, name)[:5]


def _scan_with_states(data: bytes, name: str):
    """All schemas, channels (by id), metadata, attachments and messages of MCAP bytes, but the
    JointState messages: arrays (n, size) uint8 of their whole records, in file order.

    Any valid layout reads: messages in chunks (CRC checked, any compression the mcap library
    decodes) or in the data section, in any order. A run of JointState records of one size up
    to a section's end, as fpcell writes them, is taken in one piece; message indexes and the
    summary section are skipped.
    """
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    metadata: list[tuple[str, dict[str, str]]] = []
    attachments: list[tuple[str, bytes]] = []
    messages: list[Message] = []
    state_records: list[np.ndarray] = []
    found = (schemas, channels, messages, state_records)
    try:
        magic = len(MCAP0_MAGIC)
        if len(data) < 2 * magic or data[:magic] != MCAP0_MAGIC or data[-magic:] != MCAP0_MAGIC:
            raise ValueError("no MCAP magic at the start and end")
        opcode = None
        top = memoryview(data)[: len(data) - magic]
        for opcode, start, body in _records(top, magic):
            if opcode == Opcode.METADATA:
                record = Metadata.read(_stream(body))
                metadata.append((record.name, record.metadata))
            elif opcode == Opcode.ATTACHMENT:
                record = Attachment.read(_stream(body))
                attachments.append((record.name, record.data))
            elif opcode == Opcode.CHUNK:
                stream, size = get_chunk_data_stream(Chunk.read(_stream(body)), validate_crc=True)
                chunk = memoryview(stream.read(size))
                for record in _records(chunk, 0):
                    if _message_records(chunk, record, found) == "rest":
                        break
            else:
                _message_records(top, (opcode, start, body), found)
        if opcode != Opcode.FOOTER:
            raise ValueError("the last record is not a footer")
    except Exception as exc:  # the MCAP parser raises many types on bad bytes
        reason = str(exc) or type(exc).__name__
        raise ArtefactError(f"{name}: not a valid MCAP file (truncated or corrupt): {reason}") from None
    return schemas, channels, metadata, attachments, messages, state_records


def _message_records(section: memoryview, record, found) -> str | None:
    """File a schema, channel or message record (opcode, offset, body) of ``section`` into
    ``found`` = (schemas, channels, messages, state records); "rest" when the JointState record
    at the offset starts a run of like records to the section's end, all filed."""
    schemas, channels, messages, state_records = found
    opcode, start, body = record
    if opcode == Opcode.SCHEMA:
        schema = Schema.read(_stream(body))
        schemas[schema.id] = schema
    elif opcode == Opcode.CHANNEL:
        channel = Channel.read(_stream(body))
        channels[channel.id] = channel
    elif opcode == Opcode.MESSAGE:
        channel = channels.get(struct.unpack_from("<H", body)[0])
        if channel is None or channel.topic != JOINT_STATES_TOPIC:
            messages.append(Message.read(_stream(body), len(body)))
            return None
        size = 9 + len(body)
        rest = len(section) - start
        if rest % size == 0 and rest > size:
            run = np.frombuffer(section, np.uint8, offset=start, count=rest).reshape(-1, size)
            if (run[:, :11] == run[0, :11]).all():  # opcode, length and channel id of every record
                state_records.append(run)
                return "rest"
        state_records.append(np.frombuffer(section, np.uint8, offset=start, count=size).reshape(1, size))
    return None


def _records(data: memoryview, pos: int):
    """(opcode, offset, body) of the MCAP records in `data` from `pos` on."""
    while pos < len(data):
        opcode, length = struct.unpack_from("<BQ", data, pos)
        if pos + 9 + length > len(data):
            raise ValueError("a record overruns its section")
        yield opcode, pos, data[pos + 9 : pos + 9 + length]
        pos += 9 + length


def _stream(body: memoryview) -> ReadDataStream:
    return ReadDataStream(io.BytesIO(body))


def _channel(schemas: dict[int, Schema], channels: dict[int, Channel], topic: str, type_name: str, name: str):
    """The one channel on `topic`, carrying `type_name`."""
    matching = [c for c in channels.values() if c.topic == topic]
    if len(matching) != 1:
        raise _bad(name, f"expected one channel {topic}, found {len(matching)}")
    schema = schemas.get(matching[0].schema_id)
    if schema is None or schema.name != type_name:
        raise _bad(name, f"channel {topic} does not carry {type_name}")
    return matching[0]


def _one(items: list[tuple[str, object]], key: str, what: str, name: str):
    found = [value for item_name, value in items if item_name == key]
    if len(found) != 1:
        raise _bad(name, f"expected one {what} {key!r}, found {len(found)}")
    return found[0]


def _matrix(rows: list, J: int, field: str, name: str, required: bool = False) -> np.ndarray | None:
    """(n, J) float64 array of message rows; None if every row is empty and it is optional."""
    lengths = {len(row) for row in rows}
    if lengths == {0} and not required:
        return None
    if lengths != {J}:
        raise _bad(name, f"{field} rows have lengths {sorted(lengths)}, expected {J}")
    return np.array(rows, dtype=np.float64).reshape(len(rows), J)


def _check_stamps(stamps: np.ndarray, t: np.ndarray, what: str, name: str) -> None:
    if not np.array_equal(stamps, _stamps(t)):
        raise _bad(name, f"{what} time stamps do not match the stored times")


def _stamps(t: np.ndarray) -> np.ndarray:
    """Times t (n,) s as whole nanoseconds (the resolution of ROS and MCAP times), int64."""
    return np.rint(t * _NS).astype(np.int64)


def _bad(name: str, reason: str) -> ArtefactError:
    return ArtefactError(f"{name}: not a valid fpcell trajectory: {reason}")
