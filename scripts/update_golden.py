"""Regenerate the golden outputs of the reference cells (run after an intended change, review the diff).

    .venv/bin/python scripts/update_golden.py
"""

import json
import sys
import tempfile
from pathlib import Path

from click.testing import CliRunner

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from fpcell.cam.artefact import read_path  # noqa: E402
from fpcell.cli.path import main as fp_path  # noqa: E402
from test_path_cli import CELLS, GOLDEN, golden_view  # noqa: E402


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        for cell in CELLS:
            out = Path(d) / f"{cell}.npz"
            r = CliRunner().invoke(fp_path, ["--cell", cell, "-o", str(out)])
            if r.exit_code != 0:
                raise SystemExit(f"fp-path --cell {cell} failed: {r.output}")
            view = golden_view(read_path(out))
            (GOLDEN / f"{cell}.path.json").write_text(json.dumps(view, indent=1, sort_keys=True) + "\n")
            print(f"wrote {GOLDEN / f'{cell}.path.json'}")


if __name__ == "__main__":
    main()
