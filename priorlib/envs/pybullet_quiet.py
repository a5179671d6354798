"""pybullet, imported without the ``pybullet build time: …`` line its C extension writes to stderr on import (in a
notebook, a red stderr box under every cell that first imports a pybullet world). Import ``pb`` from here."""

from __future__ import annotations

import os
import sys


def _import_quietly():
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 2)
            try:
                import pybullet
            finally:
                os.dup2(saved, 2)
    finally:
        os.close(saved)
    return pybullet


pb = _import_quietly()
