"""The inverse dynamics of a whole trial at once (biomech.id.inverse_dynamics) against
Pinocchio frame by frame: RNEA with the external wrenches carried into each joint's frame, for
loads expressed in bodies as well as in the ground; and the joint placements and axes of
biomech.joint_tree (the IK's kinematics) against Pinocchio's."""

from pathlib import Path

import numpy as np
import pinocchio as pin

import biomech
import biomech.id as bid
from biomech import opensim
from biomech.joint_tree import JointTree
from tests.tolerances import ID_SOLVER_REL, ROUNDOFF, assert_close

MODELS = Path(__file__).parent / "data" / "opensim"


def states(m, T=6, seed=5):
    rng = np.random.default_rng(seed)
    lo, hi = m.lower, m.upper
    q = rng.uniform(np.maximum(lo, -1.0), np.minimum(hi, 1.0), size=(T, m.nv))
    return q, rng.normal(size=(T, m.nv)), rng.normal(size=(T, m.nv))


def test_joint_placements_and_axes_are_pinocchios():
    m = opensim.read(MODELS / "subject01.osim")
    tree = JointTree(m)
    q, _, _ = states(m)
    qf = m.coupling.phi(q)
    R, o = tree.placements(qf)
    axes = tree.axes(R)
    data = m.pin.createData()
    for t in range(len(q)):
        pin.computeJointJacobians(m.pin, data, qf[t])
        for i in range(tree.n):
            J = pin.getJointJacobian(m.pin, data, i + 1, pin.ReferenceFrame.WORLD)
            col = m.pin.joints[i + 1].idx_v
            axis = J[3:, col] if tree.revolute[i] else J[:3, col]
            assert_close(axes[t, i], axis, ROUNDOFF, f"axis of joint {i}")
            assert_close(R[t, i], data.oMi[i + 1].rotation, ROUNDOFF, "R")
            assert_close(o[t, i], data.oMi[i + 1].translation, ROUNDOFF, "o")


def test_batched_inverse_dynamics_is_rnea_frame_by_frame():
    m = opensim.read(MODELS / "subject01.osim")
    q, qd, qdd = states(m)
    time = np.arange(len(q)) * 0.01
    kin = bid.Kinematics(time, m.coordinate_names, q, qd, qdd)
    rng = np.random.default_rng(8)
    loads = [
        bid.ExternalLoad(
            name,
            body,
            time,
            300 * rng.normal(size=(len(q), 3)),
            0.1 * rng.normal(size=(len(q), 3)),
            10 * rng.normal(size=(len(q), 3)),
            force_frame,
            point_frame,
        )
        for name, body, force_frame, point_frame in (
            ("ground", "calcn_r", "ground", "ground"),
            ("in bodies", "calcn_l", "tibia_l", "calcn_l"),
            ("on the torso", "torso", "pelvis", "ground"),
        )
    ]
    tau = bid.inverse_dynamics(m, kin, loads)
    data = m.pin.createData()
    c = m.coupling
    for t in range(len(q)):
        f, d1, d2 = c.values(q[t])
        x = qd[t][c.index]
        pin.framesForwardKinematics(m.pin, data, f)
        fext = [pin.Force.Zero() for _ in range(m.pin.njoints)]
        for ld in loads:
            Rf = (
                np.eye(3)
                if ld.force_frame == "ground"
                else data.oMf[m.pin.getFrameId(ld.force_frame)].rotation
            )
            F, T = Rf @ ld.force[t], Rf @ ld.torque[t]
            p = (
                ld.point[t]
                if ld.point_frame == "ground"
                else data.oMf[m.pin.getFrameId(ld.point_frame)].act(ld.point[t])
            )
            joint = m.pin.frames[m.pin.getFrameId(ld.body)].parentJoint
            fext[joint] += data.oMi[joint].actInv(pin.Force(F, np.cross(p, F) + T))
        full = pin.rnea(m.pin, data, f, d1 * x, d1 * qdd[t][c.index] + d2 * x * x, fext)
        expected = np.bincount(c.index, weights=d1 * full, minlength=c.n)
        assert_close(tau[t], expected, ID_SOLVER_REL, f"tau at frame {t}")


def test_a_model_without_couplings_is_rnea_with_the_loads():
    """A biomech URDF model (arm7: no couplings, tau = tau_full) with a load on the forearm
    expressed in the hand's frame, against Pinocchio's RNEA with the force in the joint frame."""
    m = biomech.load("arm7")
    rng = np.random.default_rng(11)
    T = 4
    q = rng.uniform(-0.5, 0.5, size=(T, m.nv))
    qd, qdd = rng.normal(size=(T, m.nv)), rng.normal(size=(T, m.nv))
    time = np.arange(T) * 0.01
    load = bid.ExternalLoad(
        "push", "forearm", time, 20 * rng.normal(size=(T, 3)), 0.1 * rng.normal(size=(T, 3)),
        rng.normal(size=(T, 3)), "hand", "hand",
    )  # fmt: skip
    names = list(m.pin.names[1:])
    tau = bid.inverse_dynamics(m, bid.Kinematics(time, names, q, qd, qdd), [load])
    data = m.pin.createData()
    for t in range(T):
        pin.framesForwardKinematics(m.pin, data, q[t])
        hand = data.oMf[m.pin.getFrameId("hand")]
        F, p = hand.rotation @ load.force[t], hand.act(load.point[t])
        fext = [pin.Force.Zero() for _ in range(m.pin.njoints)]
        joint = m.pin.frames[m.pin.getFrameId("forearm")].parentJoint
        fext[joint] = data.oMi[joint].actInv(
            pin.Force(F, np.cross(p, F) + hand.rotation @ load.torque[t])
        )
        expected = pin.rnea(m.pin, data, q[t], qd[t], qdd[t], fext)
        assert_close(tau[t], expected, ID_SOLVER_REL, f"tau at frame {t}")
