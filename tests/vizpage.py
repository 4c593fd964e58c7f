"""Test helpers for biomech.viz: read back the commands inside an exported page, project world
points with the page's camera, and screenshot a page in headless Chromium."""

from __future__ import annotations

import base64
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import umsgpack

from biomech.viz import scene as sc

_COMMAND = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)')

#: the flags of FIELD-NOTES.md (SwiftShader, no background networking)
CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--virtual-time-budget=5000",
]
WIDTH, HEIGHT = 800, 600


def commands(html: str) -> list[dict]:
    """Every meshcat command embedded in a static page, decoded from base64 msgpack."""
    return [umsgpack.unpackb(base64.b64decode(m)) for m in _COMMAND.findall(html)]


def by_path(cmds: list[dict], kind: str) -> dict[str, dict]:
    """The commands of one type, keyed by meshcat path."""
    return {c["path"]: c for c in cmds if c["type"] == kind}


def matrix(cmd: dict) -> np.ndarray:
    """The 4x4 matrix of a set_transform command (sent column-major)."""
    return np.array(cmd["matrix"], dtype=float).reshape(4, 4).T


def camera(cmds: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    """(c, P): the world point the page's camera looks at and the camera position (world)."""
    shift = matrix(by_path(cmds, "set_transform")["/meshcat"])
    c = -shift[:3, 3]
    pos = by_path(cmds, "set_property")["/Cameras/default/rotated/<object>"]["value"]
    return c, c + np.array([pos[0], -pos[2], pos[1]])


def project(points: np.ndarray, cmds: list[dict], width: int = WIDTH,
            height: int = HEIGHT) -> np.ndarray:
    """Pixel coordinates (K, 2) (column, row) of world points seen by the page's camera: a
    pinhole looking from P at c with the world z axis up and meshcat's vertical field of view."""
    c, P = camera(cmds)
    f = (c - P) / np.linalg.norm(c - P)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    d = np.asarray(points, dtype=float) - P
    depth = d @ f
    t = np.tan(np.radians(sc.CAMERA_FOV_DEG) / 2)
    x_ndc = (d @ r) / depth / (t * width / height)
    y_ndc = (d @ u) / depth / t
    return np.c_[(x_ndc + 1) / 2 * width, (1 - y_ndc) / 2 * height]


def screenshot(page: Path, out: Path) -> np.ndarray:
    """Open ``page`` in headless Chromium and return the screenshot as an (H, W, 3) uint8 array."""
    from PIL import Image

    exe = shutil.which("chromium")
    assert exe is not None, "chromium is not installed: apt-get install -y chromium (.ci/run does)"
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
             f"--window-size={WIDTH},{HEIGHT}", f"--screenshot={out}", page.resolve().as_uri()],
            check=True, capture_output=True, timeout=120,
        )
    with Image.open(out) as img:
        return np.asarray(img.convert("RGB"))
