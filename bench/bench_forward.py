"""Forward simulation of Arm26 driven by OpenSim CMC's excitations: biomech vs OpenSim 4.6's
Manager in the same run, on the same file, from the same initial state.

Arm26 (tests/data/opensim/arm26.osim: 6 Thelen2003 muscles, 2 coordinates) replays the
excitations and reserve torques of OpenSim's CMC tutorial (arm26_controls.sto, 0.03-0.99 s)
from the first row of its states (arm26_states.sto), the file and the state as the tests make
them (tests/test_muscles_forward.py: ``arm26_file``, ``cmc_run``). OpenSim: a
PrescribedController of piecewise-linear functions and CoordinateActuators (optimal force 1 N m)
for the reserves, Manager (Runge-Kutta-Merson) at each accuracy. biomech:
``biomech.muscles.forward.simulate`` with each integrator and relative tolerance; the compiled
integrators ("compiled": Dormand-Prince 5(4); "imex": the additive Runge-Kutta scheme implicit
in the fibre lengths) are compiled (or loaded from numba's cache) by a warm-up run first,
timed and printed apart.

Accuracy: the largest difference of the coordinates (rad, at 0.01 s output steps) from each
tool's own reference run (OpenSim at accuracy 1e-10, biomech LSODA at rtol 1e-9); the two
references are compared too. Time: process CPU time of the integration (s), the least of
``REPEATS`` runs for OpenSim and the compiled integrators; the real-time factor is simulated
seconds per CPU second. The ratio at matched accuracy sets each biomech run against the
cheapest OpenSim run that is at least as accurate.

    python -m bench.bench_forward        (from the checkout root; OpenSim's log goes to a
                                          temporary folder; --cylinders: Arm26 without its
                                          ellipsoid wraps, for both tools)
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

#: OpenSim's Manager accuracies and biomech's (method, rtol) settings timed
OPENSIM_ACCURACIES = (1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7)
BIOMECH_SETTINGS = (
    ("imex", 1e-3),
    ("imex", 1e-4),
    ("imex", 1e-5),
    ("imex", 1e-6),
    ("imex", 1e-7),
    ("compiled", 1e-5),
    ("compiled", 1e-6),
    ("compiled", 1e-7),
    ("compiled", 1e-8),
    ("compiled", 1e-9),
    ("LSODA", 1e-5),
    ("LSODA", 1e-6),
    ("LSODA", 1e-7),
    ("BDF", 1e-6),
    ("Radau", 1e-5),
    ("RK45", 1e-6),
)
#: OpenSim's runs and the compiled integrators' are timed this many times, the least CPU time
#: kept (the machine's noise is +-30 % on OpenSim's runs); SciPy's once
REPEATS = 3
REFERENCE_ACCURACY = 1e-10
#: biomech's own reference run (each tool's error is measured against its own reference)
REFERENCE_METHOD, REFERENCE_RTOL = "LSODA", 1e-9
#: the two references are compared up to this time (s) and over the run: later the replayed
#: elbow leaves its range and the motion grows sensitive to the integration error
AGREE_S = 0.7
OUTPUT_DT = 0.01


def main() -> None:
    cylinders = "--cylinders" in sys.argv[1:]
    os.chdir(tempfile.mkdtemp(prefix="bench_forward_"))
    from biomech.muscles.forward import simulate
    from tests.osim_forward import manager_run
    from tests.test_muscles_forward import arm26_file, cmc_run, read

    ellipsoids = not cylinders
    path = arm26_file(Path("."), ellipsoids=ellipsoids)
    model = read(path)
    controls, _, exc, torques, (q0, v0, a0, l0) = cmc_run(model)
    coords = model.coordinate_names
    t0, t1 = float(controls.time[0]), float(controls.time[-1])
    times = np.append(np.arange(t0, t1 - 1e-9, OUTPUT_DT), t1)
    span = t1 - t0
    print(
        f"Arm26 {'with' if ellipsoids else 'without'} its ellipsoid wraps, {span:.2f} s of CMC "
        f"excitations ({len(controls.time)} samples), outputs every {OUTPUT_DT} s"
    )
    ref = manager_run(
        path, controls.time, exc, times, coords, q0, v0, a0, l0, torques, REFERENCE_ACCURACY
    )
    print(f"OpenSim's reference: accuracy {REFERENCE_ACCURACY:g}, {ref.seconds:.2f} s CPU")

    def run(method: str, rtol: float, repeats: int = 1) -> tuple[float, np.ndarray, int]:
        best = np.inf
        for _ in range(repeats):
            start = time.process_time()
            sim = simulate(
                model, controls.time, exc, q0=q0, v0=v0, a0=a0, fiber_lengths=l0,
                torques=torques, times=times, method=method, rtol=rtol,
            )  # fmt: skip
            best = min(best, time.process_time() - start)
        return best, sim.q, sim.evaluations

    start = time.perf_counter()
    for method in ("compiled", "imex"):
        simulate(
            model, controls.time, exc, q0=q0, v0=v0, a0=a0, fiber_lengths=l0, torques=torques,
            times=times[:3], t_end=times[2], method=method,
        )  # fmt: skip
    print(
        f"warm-up of the compiled integrators (numba compiles or loads its cache): "
        f"{time.perf_counter() - start:.2f} s wall"
    )
    seconds, own, evaluations = run(REFERENCE_METHOD, REFERENCE_RTOL)
    print(
        f"biomech's reference: {REFERENCE_METHOD} rtol {REFERENCE_RTOL:g}, {seconds:.2f} s CPU, "
        f"{evaluations} evaluations"
    )
    early = times <= AGREE_S
    print(
        "the two references differ by "
        f"{np.max(np.abs(own[early] - ref.q[early])):.2e} rad up to {AGREE_S} s and "
        f"{np.max(np.abs(own - ref.q)):.2e} rad over the run"
    )
    print(
        f"{'tool':<9} {'setting':<16} {'CPU s':>7} {'x real time':>11} "
        f"{'max |dq| to ' + str(AGREE_S) + ' s':>17} {'over the run':>13}"
    )
    rows = []

    def errors(q: np.ndarray, reference: np.ndarray) -> tuple[float, float]:
        d = np.abs(q - reference)
        return float(np.max(d[early])), float(np.max(d))

    for acc in OPENSIM_ACCURACIES:
        runs = [
            manager_run(path, controls.time, exc, times, coords, q0, v0, a0, l0, torques, acc)
            for _ in range(REPEATS)
        ]
        seconds = min(r.seconds for r in runs)
        rows.append(("OpenSim", f"accuracy {acc:g}", seconds, *errors(runs[0].q, ref.q)))
    for method, rtol in BIOMECH_SETTINGS:
        repeats = REPEATS if method in ("compiled", "imex") else 1
        seconds, q, evaluations = run(method, rtol, repeats)
        rows.append(("biomech", f"{method} {rtol:g}", seconds, *errors(q, own)))
        print(f"  ({method} {rtol:g}: {evaluations} evaluations of the derivative)")
    for tool, setting, seconds, e1, e2 in rows:
        print(
            f"{tool:<9} {setting:<16} {seconds:>7.3f} {span / seconds:>11.3f} {e1:>17.2e} "
            f"{e2:>13.2e}"
        )
    # the ratio at matched accuracy (up to AGREE_S): each biomech setting against the cheapest
    # OpenSim run that is at least as accurate
    for tool, setting, seconds, err, _ in rows:
        if tool != "biomech":
            continue
        match = [r for r in rows if r[0] == "OpenSim" and r[3] <= err]
        if match:
            best = min(match, key=lambda r: r[2])
            print(
                f"biomech {setting}: OpenSim {best[1]} is as accurate in {best[2]:.2f} s "
                f"(biomech {seconds:.3f} s): OpenSim / biomech = {best[2] / seconds:.3f}"
            )


if __name__ == "__main__":
    main()
