"""The quickest real chain of artefacts: a planar-2r path (1 course, 100 points), graph (2°
positioner step) and velocity plan without stage II, for tests of the stages' options and inputs."""

from pathlib import Path

from click.testing import CliRunner

from fpcell.cli.graph import main as fp_graph
from fpcell.cli.path import main as fp_path
from fpcell.cli.plan import main as fp_plan


def planar_chain(d: Path) -> Path:
    """path.npz, graph.npz and plan.mcap written into d (returned)."""
    for cmd, *args in ((fp_path, "--cell", "planar-2r", "-o", d / "path.npz"),
                       (fp_graph, d / "path.npz", "--cell", "planar-2r", "-o", d / "graph.npz",
                        "--set", "graph.positioner=[{step_deg: 2}]"),
                       (fp_plan, d / "graph.npz", "-o", d / "plan.mcap", "--set", "plan.algorithm=velocity",
                        "--set", "plan.refine=[]")):
        r = CliRunner().invoke(cmd, [str(a) for a in args])
        assert r.exit_code == 0, r.output
    return d
