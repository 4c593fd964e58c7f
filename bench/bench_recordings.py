"""Inverse kinematics and inverse dynamics of the Gait10dof18musc subject01 walk: biomech vs
OpenSim 4.6's own tools, side by side in one run.

- **IK**: the 151 frames of subject01_walk1.trc (60 Hz) on subject01.osim, every marker the
  model and trial share weighted 1. OpenSim: its ``InverseKinematicsSolver`` (what the IK tool
  runs per frame: ``assemble`` on the first frame, ``track`` after) at the IK tool's default
  accuracy 1e-5. biomech: ``biomech.ik.solve``. Both report the mean per-frame RMS marker
  error, so the speeds are compared at the marker error each reaches.
- **ID**: end to end from the files, as a user runs it: OpenSim's ``InverseDynamicsTool``
  (reads the model, the motion and the ExternalLoads, filters at 6 Hz, splines, solves, writes
  the .sto) vs biomech (``read_storage``, ``read_external_loads``, ``biomech.id.run`` with the
  same 6 Hz filter and ``write_storage``); each reads its model once outside the clock (the
  OpenSim tool gets a fresh ``Model`` per round: its run adds the loads to it).

    python -m bench.bench_recordings        (from the checkout root)

Prints the best of several rounds (process CPU time, s: steadier than the wall clock on a
shared machine; biomech's ID runs once before, which loads its compiled kernels), the
ratios OpenSim / biomech against the goals (IK >= 5x at the same marker error, ID >= 20x
including filtering) and the largest difference between the two results. OpenSim writes
opensim.log and its outputs into a temporary folder.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import opensim as osim

import biomech.opensim
from biomech import id as bid
from biomech import ik
from biomech.io import read_external_loads, read_storage, read_trc, write_storage

ROOT = Path(__file__).resolve().parent.parent / "tests" / "data"
MODEL = ROOT / "opensim" / "subject01.osim"
TRC = ROOT / "recordings" / "subject01_walk1.trc"
MOTION = ROOT / "recordings" / "subject01_walk_IK.mot"
GRF = ROOT / "recordings" / "subject01_walk_grf.xml"
ROUNDS = 5
#: OpenSim's IK tool default accuracy
OPENSIM_ACCURACY = 1e-5
#: biomech's stop (relative cost decrease of a step) run beside its default: the marker
#: error it reaches is OpenSim's at its accuracy 1e-5 (printed side by side)
LOOSE = 1e-5
GOAL_IK, GOAL_ID = 5.0, 20.0


@contextlib.contextmanager
def quiet_stdout():
    """File descriptor 1 sent to /dev/null (OpenSim's C++ prints there)."""
    sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(null)
        os.close(saved)


def best(fn, rounds: int = ROUNDS) -> float:
    times = []
    for _ in range(rounds):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return min(times)


def opensim_ik(om, state, trc: Path, times: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """OpenSim's IK solver over the trial's ``times``: q (T, n) in the coordinate set's order
    (the markers reference is built inside the clock: the tool reads its file too)."""
    solver = osim.InverseKinematicsSolver(
        om,
        osim.MarkersReference(str(trc), osim.SetMarkerWeights()),
        osim.SimTKArrayCoordinateReference(),
        float("inf"),
    )
    solver.setAccuracy(OPENSIM_ACCURACY)
    cs = om.getCoordinateSet()
    out = np.empty((len(times), cs.getSize()))
    for k, t in enumerate(times):
        state.setTime(float(t))
        solver.assemble(state) if k == 0 else solver.track(state)
        for i in range(cs.getSize()):
            out[k, i] = cs.get(i).getValue(state)
    return out, [cs.get(i).getName() for i in range(cs.getSize())]


def mean_rms(model, q: np.ndarray, markers) -> float:
    """Mean over the frames of the RMS error of the markers in both the model and the trial."""
    names = [m for m in model.markers if m in markers.names]
    idx = [list(model.markers).index(m) for m in names]
    cols = [markers.names.index(m) for m in names]
    rms = [
        np.sqrt(
            np.mean(np.sum((model.marker_positions(x)[idx] - markers.positions[k, cols]) ** 2, 1))
        )
        for k, x in enumerate(q)
    ]
    return float(np.mean(rms))


def verdict(ratio: float, goal: float) -> str:
    return "met" if ratio >= goal else "not met"


def main() -> int:
    osim.Logger.setLevelString("error")
    model = biomech.opensim.read(MODEL)
    markers = read_trc(TRC)
    here = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        try:
            om = osim.Model(str(MODEL))
            state = om.initSystem()
            out: dict = {}

            def run_osim_ik():
                out["osim_q"], out["osim_names"] = opensim_ik(om, state, TRC, markers.time)

            def run_ik(tolerance):
                def run():
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        out[tolerance] = ik.solve(model, read_trc(TRC), cost_tolerance=tolerance)

                return run

            t_osim_ik = best(run_osim_ik)
            t_ik = {tol: best(run_ik(tol)) for tol in (ik.COST_TOLERANCE, LOOSE)}

            models: list = []

            def make_tool():
                """A tool on a fresh model (its run adds the external loads to the model)."""
                tool = osim.InverseDynamicsTool()
                models.append(osim.Model(str(MODEL)))  # the tool keeps a raw pointer to it
                tool.setModel(models[-1])
                tool.setCoordinatesFileName(str(MOTION))
                tool.setExternalLoadsFileName(str(GRF))
                tool.setLowpassCutoffFrequency(6.0)
                tool.setStartTime(0.0)
                tool.setEndTime(2.5)
                excluded = osim.ArrayStr()
                excluded.append("Muscles")
                tool.setExcludedForces(excluded)
                tool.setResultsDir(tmp)
                tool.setOutputGenForceFileName("osim_ID.sto")
                return tool

            tools = [make_tool() for _ in range(ROUNDS)]

            def run_osim_id():
                with quiet_stdout():  # the tool prints the model's summary
                    assert tools.pop().run()

            def run_id():
                loads = bid.loads_from_external(read_external_loads(GRF))
                out["id"] = bid.run(model, read_storage(MOTION), loads, 6.0)
                write_storage(Path(tmp) / "biomech_ID.sto", out["id"])

            run_id()  # warm-up: the first call loads (or compiles) biomech's numba kernels
            t_osim_id, t_id = best(run_osim_id), best(run_id)
            theirs = read_storage(Path(tmp) / "osim_ID.sto")
        finally:
            os.chdir(here)

    order = [out["osim_names"].index(c) for c in model.coordinate_names]
    q_osim = out["osim_q"][:, order]
    rms_osim = mean_rms(model, q_osim, markers)
    tight = out[ik.COST_TOLERANCE].q
    did = np.max(np.abs(out["id"].data - theirs.columns(out["id"].labels)))
    T = len(markers.time)
    print(f"Gait10dof18musc subject01 walk: {T} marker frames, {model.nq} coordinates")
    print(
        f"  IK  OpenSim InverseKinematicsSolver, accuracy {OPENSIM_ACCURACY:g}  "
        f"{t_osim_ik:7.3f} s   mean RMS marker error {rms_osim * 1e3:.6f} mm   "
        f"max |q - q_tight| {np.max(np.abs(q_osim - tight)):.1e}"
    )
    for tol, t in t_ik.items():
        sol = out[tol]
        print(
            f"      biomech.ik.solve, cost_tolerance {tol:g}     {t:7.3f} s"
            f"   mean RMS marker error {float(np.mean(sol.rms)) * 1e3:.6f} mm   "
            f"max |q - q_tight| {np.max(np.abs(sol.q - tight)):.1e}   "
            f"ratio {t_osim_ik / t:5.2f}x"
        )
    r_ik = t_osim_ik / t_ik[LOOSE]
    print(f"      goal >= {GOAL_IK:.0f}x at the same marker error: {verdict(r_ik, GOAL_IK)}")
    print(f"  ID  OpenSim InverseDynamicsTool (6 Hz, files in and out)  {t_osim_id:7.3f} s")
    print(
        f"      biomech read + id.run + write_storage          {t_id:7.3f} s"
        f"   max |diff| {did:.1e} N m"
    )
    r_id = t_osim_id / t_id
    print(f"      ratio {r_id:5.2f}x   goal >= {GOAL_ID:.0f}x: {verdict(r_id, GOAL_ID)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
