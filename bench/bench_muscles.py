"""Moment arms of all muscles per state: biomech vs OpenSim 4.6, side by side in one run.

Models from tests/data/opensim: Gait10dof18musc (18 Millard2012 muscles, 10 coordinates, via,
conditional and moving points), subject01 (the same scaled), and Arm26 (6 Thelen2003 muscles,
2 coordinates, wraps over three cylinders and two ellipsoids), the same file for both.
States: coordinates drawn uniformly inside their ranges (seeded). OpenSim: per state,
``Coordinate.setValue`` for every coordinate, ``realizePosition``, then
``GeometryPath.computeMomentArm(state, coordinate)`` for every muscle and coordinate (the whole
m x nv matrix, as biomech returns it). biomech: ``biomech.muscles.moment_arms(model, q)``.

    python -m bench.bench_muscles        (from the checkout root; OpenSim's log goes to a
                                          temporary folder)

Prints the best of several rounds, OpenSim's and biomech's in turn (process CPU time per state,
ms), the ratio OpenSim / biomech and the largest difference of the two results (m). biomech's
compiled path evaluation is warmed up first (compiled, or loaded from numba's cache) and its
first call's time printed apart.
"""

from __future__ import annotations

import os
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import opensim as osim

import biomech.opensim
from biomech.muscles import moment_arms

DATA = Path(__file__).resolve().parent.parent / "tests" / "data" / "opensim"
ROUNDS = 5
STATES = 20


def best(*fns) -> list[float]:
    """The best of ``ROUNDS`` process CPU times of each function, the functions taking turns
    round by round (so that a change of load on a shared machine meets them alike)."""
    times = [[] for _ in fns]
    for _ in range(ROUNDS):
        for fn, t in zip(fns, times, strict=True):
            t0 = time.process_time()
            fn()
            t.append(time.process_time() - t0)
    return [min(t) for t in times]


def bench(name: str) -> None:
    path = DATA / f"{name}.osim"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = biomech.opensim.read(path)
    om = osim.Model(str(path))
    state = om.initSystem()
    coords = [om.getCoordinateSet().get(c) for c in model.coordinate_names]
    paths = [om.getMuscles().get(m.name).getGeometryPath() for m in model.muscles]
    rng = np.random.default_rng(0)
    qs = [model.random_q(rng) for _ in range(STATES)]
    theirs = np.empty((STATES, len(paths), len(coords)))

    def run_opensim():
        for s, q in enumerate(qs):
            for c, v in zip(coords, q, strict=True):
                c.setValue(state, float(v), False)
            om.realizePosition(state)
            for k, p in enumerate(paths):
                for i, c in enumerate(coords):
                    theirs[s, k, i] = p.computeMomentArm(state, c)

    ours = np.empty_like(theirs)
    t0 = time.perf_counter()
    moment_arms(model, qs[0])  # warm-up: numba compiles the kernels or loads them from its cache
    first = time.perf_counter() - t0

    def run_biomech():
        for s, q in enumerate(qs):
            ours[s] = moment_arms(model, q)

    t_os, t_bm = (t / STATES for t in best(run_opensim, run_biomech))
    print(
        f"{name:16s} {len(paths):3d} muscles x {len(coords):2d} coordinates: "
        f"OpenSim {1e3 * t_os:8.3f} ms/state, biomech {1e3 * t_bm:7.3f} ms/state, "
        f"ratio {t_os / t_bm:6.1f}x, max |difference| {np.max(np.abs(ours - theirs)):.1e} m "
        f"(first call {first:.2f} s)"
    )


def main() -> None:
    osim.Logger.setLevelString("off")
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)  # OpenSim writes opensim.log into the working folder
        try:
            for name in ("arm26", "gait10dof18musc", "subject01"):
                bench(name)
        finally:
            os.chdir(cwd)


if __name__ == "__main__":
    main()
