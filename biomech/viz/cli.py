"""``biomech view MODEL [--q Q ...] --html FILE``: a self-contained HTML page of a model at q.

MODEL is a registered model name (``biomech models``) or the path of a URDF file; its visuals are
drawn (``package://`` meshes are looked up next to the file). Without ``--q`` the model is shown
at its neutral configuration.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from biomech.errors import InvalidInputError, URDFError
from biomech.viz.html import pose_html
from biomech.viz.overlays import CenterOfMass, JointAxes
from biomech.viz.scene import describe_joints, model_pair


def register(subparsers: Any) -> None:
    """Add the ``view`` command."""
    p = subparsers.add_parser(
        "view",
        help="write a self-contained HTML view of a model at a configuration",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("model", metavar="MODEL", help="registered model name or path to a .urdf file")
    p.add_argument("--q", type=float, nargs="+", metavar="Q",
                   help="the nq joint coordinates in Pinocchio order (default: neutral)")
    p.add_argument("--html", required=True, metavar="FILE", help="HTML file to write")
    p.add_argument("--joint-axes", action="store_true", help="draw every joint axis")
    p.add_argument("--com", action="store_true", help="draw the centre of mass")
    p.set_defaults(func=run)


def load_model(spec: str) -> Any:
    """A registered model by name, or ``(pin_model, visual_model)`` read from a URDF path."""
    path = Path(spec)
    if path.suffix.lower() != ".urdf":
        import biomech

        return biomech.load(spec)
    if not path.is_file():
        raise URDFError(f"URDF file {path} does not exist")
    try:
        model = pin.buildModelFromUrdf(str(path))
        visual = pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.VISUAL,
                                       package_dirs=[str(path.parent)])
    except (ValueError, RuntimeError) as exc:
        raise URDFError(f"cannot read URDF file {path}: {exc}") from exc
    return model, visual


def run(args: argparse.Namespace) -> int:
    model = load_model(args.model)
    pin_model, _ = model_pair(model)
    if args.q is None:
        q = pin.neutral(pin_model)
    elif len(args.q) != pin_model.nq:
        raise InvalidInputError(
            f"--q needs nq = {pin_model.nq} numbers for {args.model}, got {len(args.q)}; "
            f"joints (in order): {describe_joints(pin_model)}"
        )
    else:
        q = np.array(args.q)
    overlays = ([JointAxes()] if args.joint_axes else []) + ([CenterOfMass()] if args.com else [])
    out = pose_html(model, q, args.html, overlays=overlays)
    print(f"wrote {out}")
    return 0
