"""``biomech simulate-muscles MODEL.osim --controls FILE.sto --out DIR``: the motion the
muscles' excitations produce (:func:`biomech.muscles.forward.simulate`).

The controls file is an OpenSim Storage file (e.g. CMC's ``_controls.sto``) with one column of
excitations per muscle of the model; a column of a coordinate actuator (CMC's reserves) is
mapped with ``--torque COLUMN=COORDINATE[:OPTIMAL_FORCE]`` (generalized force = control x
optimal force, default 1 N m, as OpenSim's ``CoordinateActuator``). ``--initial FILE.sto``
takes the initial coordinates, speeds, activations and fibre lengths from the first row of a
states file (OpenSim's names: ``<coordinate>``, ``<coordinate>_u``, ``<muscle>.activation``,
``<muscle>.fiber_length``; any it lacks keep their defaults: the coordinates' defaults at rest,
the first excitations, the compliant-tendon equilibrium).

DIR receives ``states.sto`` (q in rad or m, speeds, activations, fibre lengths, OpenSim's
column names), ``states.csv`` (the same plus excitations, path lengths and tendon forces), the
figure ``states.png`` (coordinates, activations and fibre lengths over time) and the animation
``animation.html``; it is written whole or not at all.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from biomech.errors import InvalidInputError
from biomech.muscles.forward import METHODS

if TYPE_CHECKING:
    from biomech.coupling import CoupledModel
    from biomech.io.table import Table
    from biomech.muscles.forward import Simulation

#: default step of the output times (s)
OUTPUT_DT = 0.01
#: a progress bar is shown (on stderr) for runs of more simulated seconds than this
PROGRESS_SECONDS = 0.2


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "simulate-muscles",
        help="forward simulation of an OpenSim model driven by muscle excitations",
        description=(
            "Integrate the motion of MODEL (.osim, Thelen2003 or Millard2012 muscles) driven "
            "by the excitations of --controls (an OpenSim .sto, one column per muscle): "
            "activation dynamics, compliant-tendon fibre lengths, joint torques, forward "
            "dynamics. --out DIR gets states.sto, states.csv, states.png and animation.html."
        ),
    )
    p.add_argument("model", help="an OpenSim 4 model file (.osim)")
    p.add_argument("--controls", required=True, help="excitations, an OpenSim Storage (.sto)")
    p.add_argument("--out", required=True, help="output folder (written whole or not at all)")
    p.add_argument(
        "--t-end", type=float, default=None, help="final time, s (default: the last control)"
    )
    p.add_argument("--dt", type=float, default=OUTPUT_DT, help="output step in s (default 0.01)")
    p.add_argument(
        "--torque",
        action="append",
        default=[],
        metavar="COLUMN=COORDINATE[:OPTIMAL_FORCE]",
        help="a controls column that drives a coordinate actuator (e.g. CMC's reserves); "
        "repeat for several",
    )
    p.add_argument(
        "--initial", default=None, help="a states .sto whose first row is the initial state"
    )
    p.add_argument(
        "--method",
        choices=METHODS,
        default=None,
        help="integrator: 'compiled' (Dormand-Prince 5(4), the default where it applies: "
        "Thelen2003 muscles, no moving path points), 'imex' (compiled, implicit in the fibre "
        "lengths: fewer steps on stiff tendons, 2e-5 rad over the Arm26 replay's first 0.7 s), or "
        "SciPy's (LSODA, the default elsewhere)",
    )
    p.add_argument(
        "--rtol",
        type=float,
        default=None,
        help="relative tolerance of the integrator (default 1e-8 for 'compiled', 1e-5 for "
        "'imex', 1e-7 for SciPy's)",
    )
    p.set_defaults(func=run)


def parse_torques(
    items: list[str], controls: Table, model: CoupledModel
) -> dict[str, NDArray[np.float64]]:
    """{coordinate: generalized force samples} of the ``--torque`` mappings."""
    out: dict[str, NDArray[np.float64]] = {}
    for item in items:
        column, sep, rest = item.partition("=")
        coordinate, _, force = rest.partition(":")
        column, coordinate = column.strip(), coordinate.strip()
        try:
            optimal = float(force) if force.strip() else 1.0
        except ValueError:
            optimal = float("nan")
        if not sep or not column or not coordinate or not np.isfinite(optimal):
            raise InvalidInputError(
                f"--torque must be COLUMN=COORDINATE[:OPTIMAL_FORCE], got {item!r}"
            )
        if column not in controls.labels:
            raise InvalidInputError(
                f"--torque names column {column!r}, which {controls.source} lacks; its "
                f"columns are: {', '.join(controls.labels)}"
            )
        if coordinate not in model.coordinate_names:
            raise InvalidInputError(
                f"--torque names coordinate {coordinate!r}, which model {model.name!r} lacks; "
                f"its coordinates are: {', '.join(model.coordinate_names)}"
            )
        out[coordinate] = out.get(coordinate, 0.0) + optimal * controls.column(column)
    return out


def excitations(
    controls: Table, model: CoupledModel, torque_columns: set[str]
) -> dict[str, NDArray[np.float64]]:
    """{muscle: excitation samples}: every column not mapped by ``--torque`` must be a muscle."""
    names = [m.name for m in model.muscles or []]
    unknown = [c for c in controls.labels if c not in names and c not in torque_columns]
    if unknown:
        raise InvalidInputError(
            f"{controls.source} has controls for {', '.join(map(repr, unknown))}, which are not "
            f"muscles of model {model.name!r} (its muscles: {', '.join(names)}); map a "
            "coordinate actuator's column with --torque COLUMN=COORDINATE[:OPTIMAL_FORCE]"
        )
    return {c: controls.column(c) for c in controls.labels if c in names}


def initial_state(path: str, model: CoupledModel) -> dict[str, NDArray[np.float64] | None]:
    """q0, v0, a0, fiber_lengths from the first row of the states file ``path`` (None: the
    file lacks a column, so the default is kept)."""
    from biomech.io.storage import read_storage

    states = read_storage(path)
    if states.in_degrees:
        raise InvalidInputError(f"{path}: states in degrees; give them in radians (inDegrees=no)")
    row = dict(zip(states.labels, states.data[0], strict=True))

    def pick(names: list[str]) -> NDArray[np.float64] | None:
        if not all(n in row for n in names):
            return None
        return np.array([row[n] for n in names])

    coords, muscles = model.coordinate_names, [m.name for m in model.muscles or []]
    return {
        "q0": pick(coords),
        "v0": pick([f"{c}_u" for c in coords]),
        "a0": pick([f"{m}.activation" for m in muscles]),
        "fiber_lengths": pick([f"{m}.fiber_length" for m in muscles]),
    }


def states_table(sim: Simulation, full: bool) -> Table:
    """The states (and with ``full`` the excitations, path lengths and forces) as a Table."""
    from biomech.io.table import Table

    labels = list(sim.coordinates) + [f"{c}_u" for c in sim.coordinates]
    cols = [sim.q, sim.v]
    for m, name in enumerate(sim.muscles):
        labels += [f"{name}.activation", f"{name}.fiber_length"]
        cols += [sim.a[:, m : m + 1], sim.fiber_length[:, m : m + 1]]
    if full:
        for key, arr in (("excitation", sim.u), ("length", sim.length), ("force", sim.force)):
            labels += [f"{name}.{key}" for name in sim.muscles]
            cols.append(arr)
    return Table(sim.t, labels, np.hstack(cols), name="biomech_simulate_muscles")


def figure(sim: Simulation, model: CoupledModel, path: Path) -> Path:
    """Coordinates, activations (excitations dashed) and fibre lengths over time."""
    from biomech.viz.figures import PANEL_HEIGHT_IN, WIDTH_IN, drawing, save

    rotational = [model.motion_types.get(c) == "rotational" for c in sim.coordinates]
    with drawing(WIDTH_IN, 3 * PANEL_HEIGHT_IN, 3, sharex=True) as (fig, axes):
        ax = axes[:, 0]
        for k, c in enumerate(sim.coordinates):
            ax[0].plot(sim.t, np.degrees(sim.q[:, k]) if rotational[k] else sim.q[:, k], label=c)
        ax[0].set_ylabel("q (deg or m)")
        for m, name in enumerate(sim.muscles):
            (line,) = ax[1].plot(sim.t, sim.a[:, m], label=name)
            ax[1].plot(sim.t, sim.u[:, m], "--", color=line.get_color(), lw=0.8)
            ax[2].plot(sim.t, 100 * sim.fiber_length[:, m], label=name)
        ax[1].set_ylabel("activation (excitation dashed)")
        ax[2].set_ylabel("fibre length (cm)")
        ax[2].set_xlabel("t (s)")
        for a in ax:
            a.legend(fontsize="small", ncols=3, loc="best")
        fig.suptitle(f"{model.name}: forward simulation driven by muscle excitations")
        return save(fig, path)


def run(args: argparse.Namespace) -> int:
    from biomech.atomic import atomic_dir, check_dir
    from biomech.errors import URDFWarning
    from biomech.io.storage import read_storage, write_csv, write_storage
    from biomech.muscles.animation import write_html
    from biomech.muscles.forward import check_controls, simulate
    from biomech.opensim import UnmodelledWarning, read

    check_dir(args.out)  # the output policy, before anything is read
    with warnings.catch_warnings():  # the skeleton's notes (no mass, unmodelled sets): not ours
        warnings.simplefilter("ignore", UnmodelledWarning)
        warnings.simplefilter("ignore", URDFWarning)
        model = read(args.model)
    if not model.muscles:
        raise InvalidInputError(f"{args.model} has no muscles")
    controls = read_storage(args.controls)
    torques = parse_torques(args.torque, controls, model)
    columns = {item.partition("=")[0].strip() for item in args.torque}
    exc = excitations(controls, model, columns)
    check_controls(model, controls.time, exc)  # before the progress bar starts
    initial = initial_state(args.initial, model) if args.initial else {}
    t0 = float(controls.time[0])
    t1 = float(controls.time[-1]) if args.t_end is None else float(args.t_end)
    if not (np.isfinite(args.dt) and args.dt > 0):
        raise InvalidInputError(f"--dt must be a positive number of seconds, got {args.dt}")
    if not (np.isfinite(t1) and t0 < t1 <= controls.time[-1]):
        raise InvalidInputError(
            f"--t-end must be after the first control time {t0:g} s and not after the last "
            f"{controls.time[-1]:g} s, got {args.t_end}"
        )
    times = np.arange(t0, t1, args.dt)
    times = np.append(times[times < t1 - 1e-9 * args.dt], t1)
    bar = None
    if t1 - t0 > PROGRESS_SECONDS:
        from tqdm import tqdm

        bar = tqdm(total=round(1000 * (t1 - t0)), desc="simulated", unit="ms", file=sys.stderr)
    done = [0]

    def progress(t: float) -> None:
        k = round(1000 * (t - t0))
        if bar is not None and k > done[0]:
            bar.update(k - done[0])
            done[0] = k

    try:
        sim = simulate(
            model, controls.time, exc, t_end=t1, torques=torques or None, times=times,
            method=args.method, rtol=args.rtol, progress=progress,
            q0=initial.get("q0"), v0=initial.get("v0"), a0=initial.get("a0"),
            fiber_lengths=initial.get("fiber_lengths"),
        )  # fmt: skip
    finally:
        if bar is not None:
            bar.close()
    out = Path(args.out)
    with atomic_dir(out) as tmp:
        write_storage(tmp / "states.sto", states_table(sim, full=False))
        write_csv(tmp / "states.csv", states_table(sim, full=True))
        figure(sim, model, tmp / "states.png")
        write_html(model, sim, tmp / "animation.html")
    final = ", ".join(f"{c}={v:.4g}" for c, v in zip(sim.coordinates, sim.q[-1], strict=True))
    print(
        f"simulated {t0:g}-{t1:g} s ({sim.evaluations} evaluations, {sim.seconds:.1f} s): "
        f"final {final}"
    )
    print(f"wrote {out.resolve()}/states.sto, states.csv, states.png, animation.html")
    return 0
