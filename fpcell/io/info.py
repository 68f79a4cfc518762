"""Summaries of any artefact file for ``fp-info``: envelope, provenance and payload sizes."""

import json
import os

import numpy as np

from fpcell.core.errors import ArtefactError
from fpcell.io.atomic import display_name, read_input_bytes
from fpcell.io.envelope import Envelope
from fpcell.io.npz import ENVELOPE_MEMBER, unpack_npz
from fpcell.io.trajectory_mcap import ENVELOPE_METADATA, _decode, _scan

MCAP_MAGIC = b"\x89MCAP0\r\n"
ZIP_MAGIC = b"PK\x03\x04"


def _envelope_of(data: bytes, name: str) -> tuple[str, Envelope]:
    """("npz" | "mcap", envelope) of artefact bytes, without checking kind or version."""
    if data.startswith(ZIP_MAGIC):
        _, extra = unpack_npz(data, name)
        text, fmt = extra.get(ENVELOPE_MEMBER), "npz"
    elif data.startswith(MCAP_MAGIC):
        _, _, metadata, _, _ = _scan(data, name)
        records = [m for key, m in metadata if key == ENVELOPE_METADATA]
        text, fmt = (records[0].get("envelope") if records else None), "mcap"
    else:
        raise ArtefactError(f"{name}: not an fpcell artefact (neither .npz nor MCAP); give a file an "
                            "fp-* stage wrote, or a cell directory")
    if text is None:
        raise ArtefactError(f"{name}: not a valid fpcell {fmt} artefact: no envelope")
    try:
        return fmt, Envelope.from_dict(json.loads(text))
    except ValueError as e:
        raise ArtefactError(f"{name}: bad envelope: {e}") from None


def artefact_info(path: str | os.PathLike) -> dict:
    """Plain-data summary of an artefact; the file is fully read and validated on the way."""
    name = display_name(path)
    data = read_input_bytes(path)
    fmt, env = _envelope_of(data, name)
    info = {"file": name, "format": fmt, "bytes": len(data), **env.to_dict()}
    info.pop("config")
    info["config_sections"] = sorted(env.config)
    if fmt == "npz":
        arrays, _ = unpack_npz(data, name)
        info["arrays"] = {k: {"shape": list(a.shape), "dtype": str(a.dtype)} for k, a in sorted(arrays.items())}
    else:
        art = _decode(data, env.kind, env.schema[0], name)
        info["trajectory"] = {
            "joints": list(art.joint_names), "courses": list(art.course_ids), "knots": len(art.knots.t),
            "samples": 0 if art.samples is None else len(art.samples.t),
            "duration_s": float(art.knots.t[-1] - art.knots.t[0]) if len(art.knots.t) else 0.0,
            "point_data": {k: list(np.shape(v)) for k, v in sorted(art.point_data.items())},
        }
    return info


def format_artefact_info(info: dict) -> str:
    """Readable text of ``artefact_info`` output."""
    lines = [f"{info['file']}: {info['kind']} artefact, schema {info['schema']}, {info['format']}, "
             f"{info['bytes']:,} bytes, by {info['producer']}"]
    for key, digest in sorted(info["inputs"].items()):
        lines.append(f"  input   {key:<10} {digest}")
    if info["config_sections"]:
        lines.append(f"  config  sections {', '.join(info['config_sections'])}")
    for key, value in sorted(info["summary"].items()):
        if isinstance(value, list) and len(value) > 3:  # long per-course lists: count and first entry
            lines.append(f"  summary {key}: {len(value)} entries, first {json.dumps(value[0], sort_keys=True)}")
        else:
            lines.append(f"  summary {key}: {json.dumps(value, sort_keys=True)}")
    for key, a in info.get("arrays", {}).items():
        lines.append(f"  array   {key:<28} {a['dtype']:<8} {tuple(a['shape'])}")
    if "trajectory" in info:
        t = info["trajectory"]
        lines.append(f"  joints  {', '.join(t['joints'])}")
        lines.append(f"  courses {len(t['courses'])}, knots {t['knots']}, samples {t['samples']}, "
                     f"duration {t['duration_s']:.3f} s")
    return "\n".join(lines)
