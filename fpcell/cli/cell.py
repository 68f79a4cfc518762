"""fp-cell: tools for cell authors. ``fp-cell new DIR --robot opw``: a robot URDF from OPW
parameters (and a starter cell around it) — docs/cell-format.md, "Writing a new cell"."""

from pathlib import Path

import click

from fpcell.cli.common import common_options, echo_json, reports_errors, version_option
from fpcell.core.errors import ConfigError, UsageError

OPW_KEYS = ("a1", "a2", "b", "c1", "c2", "c3", "c4")
SOURCE = "command line"  # how messages name a spec given by options


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@version_option("fp-cell")
def main() -> None:
    """Tools for writing a new cell (docs/cell-format.md)."""


@main.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("directory", metavar="DIR", type=click.Path(file_okay=False))
@click.option("--robot", type=click.Choice(["opw"]), required=True,
              help="Robot model: opw (6R, ortho-parallel with a spherical wrist).")
@click.option("--spec", "spec_file", type=click.Path(dir_okay=False), default=None,
              help="YAML with the robot as in cell.yaml's robot section (model, kinematics, joints), "
                   "or a cell.yaml whose robot is taken; instead of the options below.")
@click.option("--opw", "opw_text", metavar="a1=..,a2=..,b=..,c1=..,c2=..,c3=..,c4=..", default=None,
              help="OPW lengths in m.")
@click.option("--offsets-deg", default="0,0,0,0,0,0", show_default=True, metavar="O1,..,O6",
              help="OPW offsets per joint (deg): internal angle = sign·q − offset.")
@click.option("--sign-corrections", default="1,1,1,1,1,1", show_default=True, metavar="S1,..,S6",
              help="OPW sign corrections per joint (+1 or -1).")
@click.option("--joint", "joint_texts", multiple=True, metavar="LOWER:UPPER:VEL:ACC[:JERK]",
              help="One per joint, base to flange: range (deg), velocity (deg/s), acceleration (deg/s²) and "
                   "jerk (deg/s³, default 10 × acceleration per second); 'endless' instead of LOWER:UPPER "
                   "for a joint without limits.")
@click.option("--model", default="OPW robot", show_default=True, help="Robot model name (with --opw).")
@click.option("--brand", type=click.Choice(["abb", "kuka"]), default="abb", show_default=True,
              help="Controller of the starter cell.")
@click.option("--urdf-only", is_flag=True, help="Write robot.urdf only, not the starter cell around it.")
@click.option("--force", is_flag=True, help="Overwrite files that exist in DIR.")
@common_options
@reports_errors("fp-cell")
def new(directory, robot, spec_file, opw_text, offsets_deg, sign_corrections, joint_texts, model, brand,
        urdf_only, force, as_json, verbose, quiet) -> None:
    """Write DIR/robot.urdf for an OPW robot: FK equal to the OPW model, collision envelopes sized
    from the OPW lengths that keep clear of their neighbours inside the joint ranges. Unless
    --urdf-only, also a starter cell (cell.yaml, placeholder turntable and part) that loads and
    passes fp-info --check, to edit into your cell."""
    from fpcell.cell.opw_urdf import fk_deviation, read_robot_spec, urdf_text
    from fpcell.cell.starter import cell_files
    from fpcell.config.loader import read_yaml
    from fpcell.core.fields import Fields
    from fpcell.io.atomic import write_bytes_atomic

    if spec_file is not None:
        if opw_text is not None or joint_texts:
            raise UsageError("--spec: give the robot either in a file (--spec) or by --opw and --joint, not both")
        data = read_yaml(spec_file)
        f = Fields(data, spec_file)
        spec = read_robot_spec(f.sub("robot") if "schema" in data else f)
    else:
        try:
            spec = read_robot_spec(Fields(_options_spec(opw_text, offsets_deg, sign_corrections, joint_texts,
                                                        model), SOURCE))
        except ConfigError as e:  # a mistake on the command line: usage (exit 2)
            raise UsageError(str(e)) from None
    out = Path(directory)
    files = {"robot.urdf": urdf_text(spec).encode()} if urdf_only else cell_files(spec, out.resolve().name, brand)
    existing = [n for n in files if (out / n).exists()]
    if existing and not force:
        raise UsageError(f"{out / existing[0]}: exists; pass --force to overwrite it")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"{out}: cannot create the directory ({e.strerror})") from None
    for file_name, content in files.items():
        write_bytes_atomic(out / file_name, content)
    dp, dr = fk_deviation(spec, out / "robot.urdf")
    report = {"directory": str(out), "files": list(files), "model": spec.model,
              "fk_deviation_m": dp, "fk_deviation_rad": dr}
    if not urdf_only:
        from fpcell.cell.model import load_cell
        load_cell(out)  # the starter cell loads as written
    if as_json:
        echo_json(report)
    elif not quiet:
        step = f"fp-info {out} --check" if not urdf_only else "add it to your cell.yaml (robot.urdf: robot.urdf)"
        click.echo(f"fp-cell: wrote {', '.join(files)} to {out} for {spec.model} (URDF vs OPW FK: max "
                   f"{dp:.1e} m, {dr:.1e} rad); next: {step}")


def _options_spec(opw_text, offsets_deg, sign_corrections, joint_texts, model) -> dict:
    """The robot spec mapping (read_robot_spec's keys) from the options of ``fp-cell new``."""
    if opw_text is None:
        raise UsageError("--opw: missing; give the OPW lengths (--opw a1=..,a2=..,b=..,c1=..,c2=..,c3=..,c4=..) "
                         "or a robot file (--spec)")
    lengths = {}
    for item in opw_text.split(","):
        key, _, value = item.partition("=")
        if key.strip() not in OPW_KEYS:
            raise UsageError(f"--opw: unknown key {key.strip()!r} in {item!r}; the keys are {', '.join(OPW_KEYS)}")
        lengths[f"{key.strip()}_m"] = _number("--opw", value, item)
    missing = [k for k in OPW_KEYS if f"{k}_m" not in lengths]
    if missing:
        raise UsageError(f"--opw: missing {', '.join(missing)}; give all of {', '.join(OPW_KEYS)} (m)")
    if len(joint_texts) != 6:
        raise UsageError(f"--joint: expected 6 (one per joint, base to flange), got {len(joint_texts)}")
    joints = []
    for text in joint_texts:
        fields = text.split(":")
        endless = fields[0].strip() == "endless"
        n_range = 1 if endless else 2
        if len(fields) not in (n_range + 2, n_range + 3):
            raise UsageError(f"--joint {text}: expected LOWER:UPPER:VEL:ACC[:JERK] or endless:VEL:ACC[:JERK]")
        values = [_number("--joint", v, text) for v in fields[1 if endless else 0:]]
        entry = {"endless": True} if endless else {"lower_deg": values.pop(0), "upper_deg": values.pop(0)}
        entry.update(velocity_deg_s=values[0], acceleration_deg_s2=values[1])
        if len(values) == 3:
            entry["jerk_deg_s3"] = values[2]
        joints.append(entry)
    return {"model": model, "joints": joints,
            "kinematics": {"type": "opw", **lengths, "offsets_deg": _numbers("--offsets-deg", offsets_deg),
                           "sign_corrections": _numbers("--sign-corrections", sign_corrections)}}


def _number(option: str, text: str, item: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise UsageError(f"{option} {item}: {text.strip()!r} is not a number") from None


def _numbers(option: str, text: str) -> list[float]:
    values = [_number(option, v, text) for v in text.split(",")]
    if len(values) != 6:
        raise UsageError(f"{option} {text}: expected 6 comma-separated numbers, one per joint")
    return values
