"""pybullet's build-time banner stays out of the notebooks' stderr."""

import subprocess
import sys


def test_importing_the_pybullet_worlds_writes_nothing_to_stderr():
    code = "import priorlib.envs.bullet_twin, priorlib.envs.pirate.env; import pybullet; print(pybullet.isConnected())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "pybullet build time" not in out.stderr and out.stderr.strip() == ""
    assert out.stdout.strip() == "0"
    bare = subprocess.run([sys.executable, "-c", "import pybullet"], capture_output=True, text=True, check=True)
    assert "pybullet build time" in bare.stderr      # what the quiet import hides
