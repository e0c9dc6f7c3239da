"""A library must not choose the user's matplotlib backend: importing minirotor's plotting (and drawing)
leaves the backend the user selected."""

import os
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"


def test_importing_and_drawing_keeps_the_users_backend():
    code = (
        "import matplotlib; matplotlib.use('svg')\n"
        "import minirotor.plotting.bode, minirotor.plotting.fit, minirotor.plotting.qualities\n"
        "import minirotor.plotting.scaling, minirotor.report.vehicle, minirotor.cli\n"
        "from minirotor.model import load_preset\n"
        "from minirotor.plotting.qualities import rate_responses_plot\n"
        "from minirotor.report.document import png_bytes\n"
        "png = png_bytes(rate_responses_plot(load_preset('r50-hover').model(), pairs=[('p', 'lat')]))\n"
        "assert png[:8] == b'\\x89PNG\\r\\n\\x1a\\n', png[:8]\n"  # a PNG drawn without selecting Agg
        "print(matplotlib.get_backend())\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    env["PYTHONPATH"] = str(SRC) + os.pathsep + env.get("PYTHONPATH", "")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "svg"
