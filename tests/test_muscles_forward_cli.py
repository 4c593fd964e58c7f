"""``biomech simulate-muscles``: the files it writes say what biomech.muscles.forward computed,
the animation draws each muscle in its activation's colour along its path, and bad input is a
one-line error."""

import re

import numpy as np
import pytest

from biomech.cli import main
from biomech.io.storage import read_storage, write_storage
from biomech.io.table import Table
from biomech.muscles.animation import activation_rgb, up_rotation
from biomech.muscles.forward import simulate
from biomech.muscles.path import path_points
from biomech.viz.scene import rgb_int
from tests.osim_muscle import osim_cwd  # noqa: F401  (fixture)
from tests.test_muscles_forward import isometric_file, read, step_excitation
from tests.tolerances import FLOAT32_M
from tests.vizpage import by_path, commands, float_array

pytestmark = pytest.mark.usefixtures("osim_cwd")

#: the lever's insertion on its body (m): 3 cm off the pin's axis
INSERTION = (0.0, 0.03, 0.0)


def controls_file(folder, t, columns: dict) -> str:
    path = folder / "controls.sto"
    write_storage(path, Table(t, list(columns), np.column_stack(list(columns.values()))))
    return str(path)


def test_outputs_are_the_simulation(tmp_path, capsys):
    model_path = isometric_file("thelen2003", tmp_path, INSERTION)
    t, u = step_excitation()
    controls = controls_file(tmp_path, t, {"unit": u})
    out = tmp_path / "out"
    assert main(["simulate-muscles", model_path, "--controls", controls, "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "simulated:" in captured.err  # the progress bar of a 0.3 s run
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == [
        "animation.html", "states.csv", "states.png", "states.sto",
    ]  # fmt: skip
    model = read(model_path)
    states = read_storage(out / "states.sto")
    sim = simulate(model, t, {"unit": u}, times=states.time)
    assert np.ptp(sim.q[:, 0]) > 0.1  # the muscle turns the lever
    np.testing.assert_array_equal(states.column("pin_coord_0"), sim.q[:, 0])
    np.testing.assert_array_equal(states.column("unit.activation"), sim.a[:, 0])
    np.testing.assert_array_equal(states.column("unit.fiber_length"), sim.fiber_length[:, 0])
    full = read_storage_csv(out / "states.csv")
    np.testing.assert_array_equal(full["unit.force"], sim.force[:, 0])
    np.testing.assert_array_equal(full["unit.excitation"], sim.u[:, 0])

    # the animation: one node of lines per written frame, the muscle along its path (turned
    # so that the model's up is z) in the colour of its activation
    cmds = commands((out / "animation.html").read_text())
    objects = by_path(cmds, "set_object")
    R = up_rotation(model)
    frames = sorted({p.split("/")[4] for p in objects if p.startswith("/meshcat/overlays/lines/")})
    assert len(frames) == len(sim.t[::3])  # 100 Hz output at 30 frames per second
    for j, k in enumerate(range(0, len(sim.t), 3)):
        node = f"/meshcat/overlays/lines/{frames[j]}"
        muscle = objects[
            f"{node}/{max(int(p.split('/')[-1]) for p in objects if p.startswith(node + '/'))}"
        ]
        assert muscle["object"]["materials"][0]["color"] == rgb_int(activation_rgb(sim.a[k, 0]))
        drawn = float_array(muscle["object"]["geometries"][0]["data"]["attributes"]["position"])
        ends = path_points(model, sim.q[k])[0] @ R.T
        d = np.linalg.norm(drawn[:, None, :] - ends[None], axis=2).min(axis=0)
        assert np.all(d <= 0.004 + FLOAT32_M)  # both ends inside the tube


def test_method_chooses_the_integrator(tmp_path, capsys):
    """--method imex writes what simulate(method="imex") computes (fewer evaluations than the
    default's, the same motion within their tolerances); an unknown method is refused with the
    valid ones."""
    model_path = isometric_file("thelen2003", tmp_path, INSERTION)
    t, u = step_excitation()
    controls = controls_file(tmp_path, t, {"unit": u})
    out = tmp_path / "imex"
    args = ["simulate-muscles", model_path, "--controls", controls, "--out", str(out)]
    assert main([*args, "--method", "imex"]) == 0
    model = read(model_path)
    states = read_storage(out / "states.sto")
    sim = simulate(model, t, {"unit": u}, times=states.time, method="imex")
    np.testing.assert_array_equal(states.column("pin_coord_0"), sim.q[:, 0])
    default = simulate(model, t, {"unit": u}, times=states.time)
    assert sim.evaluations < default.evaluations
    assert np.max(np.abs(sim.q - default.q)) < 1e-3 * np.ptp(default.q)
    assert f"({sim.evaluations} evaluations" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_:
        main([*args[:-1], str(tmp_path / "x"), "--method", "euler"])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "invalid choice: 'euler'" in err and "'imex'" in err
    assert not (tmp_path / "x").exists()


def read_storage_csv(path):
    import csv

    rows = list(csv.reader(path.read_text().splitlines()))
    return {name: np.array([float(r[k]) for r in rows[1:]]) for k, name in enumerate(rows[0])}


@pytest.mark.parametrize(
    ("columns", "times", "extra", "match"),
    [
        ({"unit": 0, "BIC": 0}, None, [], r"has controls for 'BIC', which are not muscles of model"
         r" 'isometric' \(its muscles: unit\); map a coordinate actuator's column with --torque"),
        ({"unit": 1.5}, None, [], r"the excitation of 'unit' is 1.5 at t = 0.3 s; excitations "
         r"must be in \[0, 1\]"),
        ({"unit": 0}, [0.0, 0.1, 0.1, 0.3], [], r"time must increase strictly, but row 3 has "
         r"t = 0.1 s after t = 0.1 s"),
        ({"unit": 0}, None, ["--t-end", "1"], r"--t-end must be after the first control time 0 s"
         r" and not after the last 0.3 s"),
        ({"unit": 0, "r": 0}, None, ["--torque", "r=elbow"], r"--torque names coordinate "
         r"'elbow', which model 'isometric' lacks; its coordinates are: pin_coord_0"),
        ({"unit": 0}, None, ["--torque", "r"], r"--torque must be COLUMN=COORDINATE"),
    ],
)  # fmt: skip
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, columns, times, extra, match):
    model_path = isometric_file("thelen2003", tmp_path, INSERTION)
    t, u = step_excitation()
    t = t if times is None else np.array(times)
    if times is not None:  # the Storage writer refuses what the reader must catch
        path = tmp_path / "controls.sto"
        write_storage(path, Table(np.arange(4.0), ["unit"], u[:, None]))
        text = path.read_text().splitlines()
        body = [f"{ti!r}\t{r.split(chr(9))[1]}" for ti, r in zip(times, text[-4:], strict=True)]
        path.write_text("\n".join(text[:-4] + body) + "\n")
        controls = str(path)
    else:
        cols = {k: np.where(np.arange(4) == 3, v, u) if v else u for k, v in columns.items()}
        controls = controls_file(tmp_path, t, cols)
    out = tmp_path / "out"
    code = main(["simulate-muscles", model_path, "--controls", controls, "--out", str(out), *extra])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("biomech: error: ")
    assert re.search(match, err[0]), err[0]
    assert not out.exists()
