"""biomech.viz.server: the live viewer's meshcat server subprocess is always shut down."""

import urllib.request

import numpy as np
import pytest

import biomech
from biomech.errors import InvalidInputError
from biomech.viz import Viewer
from tests.vizpage import commands


def test_viewer_serves_the_page_and_stops_its_server(rng):
    m = biomech.load("arm7")
    with Viewer(m) as viewer:
        proc = viewer.server_proc
        assert proc.poll() is None
        with urllib.request.urlopen(viewer.url, timeout=10) as response:
            assert b"meshcat" in response.read().lower()
        viewer.display(m.random_q(rng))
        qs = np.array([m.random_q(rng) for _ in range(5)])
        viewer.animate(qs, 0.1)
        kinds = {c["type"] for c in commands(viewer.static_html())}
        assert {"set_object", "set_transform", "set_animation"} <= kinds
    assert proc.wait(timeout=10) is not None and proc.stdout.closed
    assert viewer.server_proc is None
    viewer.close()  # closing twice is harmless


def test_server_is_stopped_when_the_body_of_with_raises():
    m = biomech.load("leg2")
    with pytest.raises(InvalidInputError, match="q must have nq = 2"):
        with Viewer(m) as viewer:
            proc = viewer.server_proc
            viewer.display(np.zeros(5))
    assert proc.wait(timeout=10) is not None


def test_a_viewer_that_is_not_running_says_so():
    viewer = Viewer(biomech.load("leg2"))
    with pytest.raises(InvalidInputError, match="the Viewer is not running"):
        viewer.display(np.zeros(2))
