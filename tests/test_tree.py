"""biomech.tree: a Pinocchio model's tree as arrays and its recursions as compiled kernels.

Second source: Pinocchio's own rnea (with and without external forces), crba,
nonLinearEffects, frame placements and getFrameJacobian (LOCAL_WORLD_ALIGNED) at seeded
random states, on a random tree with every
joint type the kernels take (aligned and unaligned revolute and prismatic joints, a
free-flyer, massless bodies, identity and random placements, armature), on Arm26 and
Gait10dof18musc and on every URDF model biomech ships.
"""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import biomech
import biomech.opensim
from biomech import tree
from biomech.errors import UnknownFrameError, UnsupportedFeatureError
from tests.random_trees import random_inertia
from tests.tolerances import TREE_REL, assert_close

OSIM = Path(__file__).parent / "data" / "opensim"


def every_joint_type(rng: np.random.Generator) -> pin.Model:
    """A branching tree on a free-flyer with each revolute and prismatic joint type twice,
    every other placement the identity, some bodies massless, random armature; in depth-first
    order (each joint's parent on the path to the joint before it), as Pinocchio's crba needs."""
    model = pin.Model()
    model.name = "every_joint_type"
    joints = [pin.JointModelFreeFlyer()]
    for _ in range(2):
        axis = rng.normal(size=3)
        joints += [
            pin.JointModelRX(), pin.JointModelRY(), pin.JointModelRZ(),
            pin.JointModelRevoluteUnaligned(*(axis / np.linalg.norm(axis))),
            pin.JointModelRevoluteUnaligned(0.0, -1.0, 0.0),
            pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(),
            pin.JointModelPrismaticUnaligned(*(axis[::-1] / np.linalg.norm(axis))),
        ]  # fmt: skip
    path = [0]  # the universe, then the joints from the root to the last one added
    for k, joint in enumerate(joints):
        parent = path[int(rng.integers(1 if k else 0, len(path)))]
        path = path[: path.index(parent) + 1]
        placement = pin.SE3.Identity() if k % 2 else pin.SE3.Random()
        jid = model.addJoint(parent, joint, placement, f"j{k}")
        path.append(jid)
        if k % 3 == 1:
            inertia = pin.Inertia.Zero()
        else:
            mass, central = random_inertia(rng)
            inertia = pin.Inertia(mass, rng.uniform(-0.2, 0.2, 3), central)
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        model.addFrame(pin.Frame(f"b{k}", jid, 0, pin.SE3.Random(), pin.FrameType.OP_FRAME))
    model.armature = rng.uniform(0.0, 0.1, model.nv)
    return model


def urdf_models() -> list[pin.Model]:
    return [biomech.load(name).pin for name in biomech.models.names()]


def compare(model: pin.Model, rng: np.random.Generator, states: int = 3) -> None:
    t = tree.pack(model)
    data = model.createData()
    frames = [f.name for f in model.frames]
    joint, placement = t.frames(frames)
    qs, vs, as_ = [], [], []
    for _ in range(states):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v, a = rng.normal(size=model.nv), rng.normal(size=model.nv)
        qs.append(q), vs.append(v), as_.append(a)
        what = f"{model.name}"
        tau = pin.rnea(model, data, q, v, a)
        assert_close(tree.rnea(t.ints, t.reals, t.gravity, t.armature, q, v, a), tau,
                     TREE_REL, f"{what} rnea")  # fmt: skip
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        assert_close(tree.crba(t.ints, t.reals, t.armature, q), M, TREE_REL, f"{what} crba")
        h = pin.nonLinearEffects(model, data, q, v)
        assert_close(tree.nle(t.ints, t.reals, t.gravity, q, v), h, TREE_REL, f"{what} nle")
        R, o, J = tree.placements_jacobians(t.ints, t.reals, q, joint, placement)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for k in range(len(frames)):
            assert_close(R[k], data.oMf[k].rotation, TREE_REL, f"{what} {frames[k]} rotation")
            assert_close(o[k], data.oMf[k].translation, TREE_REL, f"{what} {frames[k]} origin")
            ref = pin.getFrameJacobian(model, data, k, pin.LOCAL_WORLD_ALIGNED).reshape(6, -1)
            assert_close(J[k], ref, TREE_REL, f"{what} {frames[k]} Jacobian")
        # wrenches (force, moment about the world origin) on random bodies: Pinocchio's RNEA
        # with the same forces in the joints' frames
        body = rng.integers(0, model.njoints, 3)
        wrench = rng.normal(size=(3, 6))
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        for b, w in zip(body.tolist(), wrench, strict=True):
            fext[b] += data.oMi[b].actInv(pin.Force(w[:3], w[3:]))
        ref = pin.rnea(model, data, q, v, a, fext) - pin.rnea(model, data, q, v, a)
        W, tau = np.empty((model.njoints, 12)), np.zeros(model.nv)
        tree.world_into(t.ints, t.reals, q, np.empty((model.njoints + 1, 12)), W)
        tree.subtract_wrenches_into(t.ints, t.reals, W, body, wrench, tau)
        assert_close(tau, ref, TREE_REL, f"{what} wrenches")
    q, v, a = np.array(qs), np.array(vs), np.array(as_)
    batch = tree.rnea_batch(t.ints, t.reals, t.gravity, t.armature, q, v, a)
    ref = [pin.rnea(model, data, *x) for x in zip(q, v, a, strict=True)]
    assert_close(batch, np.array(ref), TREE_REL, f"{model.name} rnea_batch")
    R, o = tree.frame_placements_batch(t.ints, t.reals, q, joint, placement)
    for s in range(states):
        pin.framesForwardKinematics(model, data, q[s])
        for k in range(len(frames)):
            assert_close(R[s, k], data.oMf[k].rotation, TREE_REL, f"{frames[k]} batch rotation")
            assert_close(o[s, k], data.oMf[k].translation, TREE_REL, f"{frames[k]} batch origin")


def test_every_joint_type_matches_pinocchio(rng):
    compare(every_joint_type(rng), rng)


@pytest.mark.parametrize("name", ["arm26.osim", "gait10dof18musc.osim"])
def test_opensim_models_match_pinocchio(name, rng):
    compare(biomech.opensim.read(OSIM / name).pin, rng)


def test_biomech_urdf_models_match_pinocchio(rng):
    for model in urdf_models():
        compare(model, rng, states=1)


def test_gravity_and_a_floating_base_match_pinocchio(rng):
    model = pin.buildModelFromUrdf(str(biomech.models.urdf_path("body")), pin.JointModelFreeFlyer())
    model.gravity = pin.Motion(rng.normal(size=3), np.zeros(3))
    compare(model, rng, states=1)


def test_a_nearly_aligned_axis_is_not_taken_for_aligned(rng):
    """(1, 1e-9, 0) normalized has x = 1.0 exactly: its y component still counts."""
    model = pin.Model()
    jid = model.addJoint(
        0, pin.JointModelRevoluteUnaligned(1.0, 1e-9, 0.0), pin.SE3.Random(), "nearly_x"
    )
    model.appendBodyToJoint(jid, pin.Inertia.Random(), pin.SE3.Identity())
    assert tree.pack(model).ints[1, 5] == -1
    compare(model, rng)


def test_an_unknown_frame_names_the_valid_ones():
    t = tree.pack(biomech.opensim.read(OSIM / "arm26.osim").pin)
    with pytest.raises(UnknownFrameError, match="has no frame 'hand'; its frames are: universe"):
        t.frames(["r_humerus", "hand"])


def test_other_joint_types_are_refused():
    model = pin.Model()
    model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    with pytest.raises(UnsupportedFeatureError, match="joint 'ball' is a JointModelSpherical"):
        tree.pack(model)
