"""URDF file -> the paper's chain data, read with :mod:`xml.etree` (not through Pinocchio).

The paper (section 3.1) describes a mechanism by, for every body i with its one-DOF joint i:
the unit axis e_i, the vector rho_ii between consecutive joint points, the vector rho_i from the
joint point to the mass centre C_i, the joint kind xi_i (0 revolute, 1 prismatic), the mass m_i
and the central inertia tensor J_Ci, all "expressed in local coordinate systems connected with
bodies". This module produces exactly that data from a URDF file.

Local frames. Body i's local frame has its origin at the joint point O_i and is parallel to the
root frame when q = 0 (so that the transformation between consecutive bodies is the pure
Rodrigues matrix of eq. 4). URDF's own link frames, which may be rotated by ``rpy``, are kept as a
constant placement of each link in its body's local frame (``link_R``, ``link_p``).

Tree convention. In a tree the "next joint" of a body is not unique, so ``rho_ii[i]`` belongs to
the child: it is the vector from the parent's joint point O_parent(i) to O_i, fixed in the
parent body and written in the parent's local frame (for a serial chain this is the paper's
rho of the preceding body). Fixed joints are merged: their child link's mass and inertia are added
to the body that carries it and its frames become constant placements on that body.

Joint order is that of ``pinocchio.buildModelFromUrdf``: depth first from the root link, the
joints leaving a link visited in byte order of their names; a continuous joint is one angle.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from biomech.errors import UnsupportedFeatureError, URDFError

#: URDF joint types the engine handles
SUPPORTED_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")


@dataclass(frozen=True)
class ChainData:
    """The paper's description of a tree of n one-DOF joints (section 3.1), root frame units SI.

    Attributes (n = number of moving joints, arrays indexed by joint/body i):
        name: robot name from the URDF.
        joint_names: (n,) names, in Pinocchio's order.
        parent: (n,) index of the parent body, -1 for the root (fixed base).
        xi: (n,) 0.0 revolute/continuous, 1.0 prismatic (paper's xi_i).
        continuous: (n,) True for URDF continuous joints (one angle here, cos/sin in Pinocchio).
        e: (n, 3) unit axis e_i in the body's local frame (= root frame at q = 0).
        rho_ii: (n, 3) vector O_parent -> O_i in the parent's local frame, m.
        rho: (n, 3) vector O_i -> C_i in body i's local frame, m.
        m: (n,) body masses, kg (fixed children merged).
        J_C: (n, 3, 3) central inertia tensors in the local frame, kg m^2.
        lower, upper: (n,) joint limits from the URDF (+-inf if none).
        root_link: name of the root link (fixed to the root frame).
        link_body: {link name: body index, -1 for links welded to the root}.
        link_R, link_p: {link name: (3, 3), (3,)} placement of the URDF link frame in the local
            frame of its body (in the root frame for root links).
    """

    name: str
    joint_names: tuple[str, ...]
    parent: np.ndarray
    xi: np.ndarray
    continuous: np.ndarray
    e: np.ndarray
    rho_ii: np.ndarray
    rho: np.ndarray
    m: np.ndarray
    J_C: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    root_link: str
    link_body: dict
    link_R: dict
    link_p: dict

    @property
    def n(self) -> int:
        return len(self.joint_names)


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw rotation R = Rz(yaw) Ry(pitch) Rx(roll), shape (3, 3)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _vec(el: ET.Element | None, attr: str, default: tuple[float, float, float], where: str):
    if el is None or el.get(attr) is None:
        return np.array(default, dtype=float)
    try:
        v = np.array([float(s) for s in el.get(attr).split()], dtype=float)
    except ValueError:
        raise URDFError(f"{where}: {attr}={el.get(attr)!r} is not three numbers") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise URDFError(f"{where}: {attr}={el.get(attr)!r} must be three finite numbers")
    return v


def _origin(el: ET.Element, where: str) -> tuple[np.ndarray, np.ndarray]:
    o = el.find("origin")
    return rpy_matrix(_vec(o, "rpy", (0, 0, 0), where)), _vec(o, "xyz", (0, 0, 0), where)


def _inertial(link: ET.Element) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, CoM in link frame, inertia about CoM in link frame) of a URDF link."""
    where = f"link {link.get('name')!r}"
    inert = link.find("inertial")
    if inert is None:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    R, c = _origin(inert, where + " inertial")
    mass_el = inert.find("mass")
    try:
        mass = float(mass_el.get("value")) if mass_el is not None else 0.0
    except (TypeError, ValueError):
        raise URDFError(f"{where}: mass value must be a number") from None
    if not (math.isfinite(mass) and mass >= 0):
        raise URDFError(f"{where}: mass {mass} must be finite and >= 0")
    ie = inert.find("inertia")
    names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    try:
        v = {k: float(ie.get(k, 0.0)) if ie is not None else 0.0 for k in names}
    except ValueError:
        raise URDFError(f"{where}: inertia entries must be numbers") from None
    J = np.array(
        [
            [v["ixx"], v["ixy"], v["ixz"]],
            [v["ixy"], v["iyy"], v["iyz"]],
            [v["ixz"], v["iyz"], v["izz"]],
        ]
    )
    return mass, c, R @ J @ R.T


def _read_root(source: str) -> ET.Element:
    try:
        if source.lstrip().startswith("<"):
            root = ET.fromstring(source)
        else:
            if not os.path.isfile(source):
                raise URDFError(f"URDF file {source!r} does not exist")
            root = ET.parse(source).getroot()
    except ET.ParseError as exc:
        raise URDFError(f"URDF is not well-formed XML: {exc}") from None
    if root.tag != "robot":
        raise URDFError(f"URDF root element is <{root.tag}>, expected <robot>")
    return root


def parse_urdf(source: str, mimic: str = "error") -> ChainData:
    """Read a URDF (file path or XML text) into the paper's chain data.

    Args:
        source: path of a ``.urdf`` file, or the XML text itself.
        mimic: ``"error"`` (default) rejects a moving joint with ``<mimic>``;
            ``"independent"`` treats it as an ordinary joint with its own coordinate, which is
            what ``pinocchio.buildModelFromUrdf(path)`` does (its ``mimic=False`` default).

    Raises:
        URDFError: malformed file, missing or duplicate links, several roots.
        UnsupportedFeatureError: planar/floating/unknown joint types, mimic joints, kinematic
            loops (a link with two parent joints); the message names the joint.
    """
    if mimic not in ("error", "independent"):
        raise UnsupportedFeatureError(f"mimic={mimic!r}; valid: 'error', 'independent'")
    robot = _read_root(source)
    links: dict[str, ET.Element] = {}
    for link in robot.findall("link"):
        name = link.get("name")
        if not name:
            raise URDFError("a <link> has no name")
        if name in links:
            raise URDFError(f"link {name!r} is defined twice")
        links[name] = link
    if not links:
        raise URDFError("URDF has no <link>")

    children: dict[str, list[ET.Element]] = {name: [] for name in links}
    parent_joint: dict[str, str] = {}
    seen_joints: set[str] = set()
    for joint in robot.findall("joint"):
        jname = joint.get("name")
        if not jname:
            raise URDFError("a <joint> has no name")
        if jname in seen_joints:
            raise URDFError(f"joint {jname!r} is defined twice")
        seen_joints.add(jname)
        jtype = joint.get("type")
        if jtype not in SUPPORTED_JOINT_TYPES:
            raise UnsupportedFeatureError(
                f"joint {jname!r} has type {jtype!r}; the covariant engine supports "
                f"{', '.join(SUPPORTED_JOINT_TYPES)} (a floating root must be written as "
                "3 prismatic + 3 revolute joints)"
            )
        if jtype != "fixed" and joint.find("mimic") is not None and mimic == "error":
            raise UnsupportedFeatureError(
                f"joint {jname!r} mimics joint "
                f"{joint.find('mimic').get('joint')!r}; mimic joints are not supported "
                "(pass mimic='independent', or --mimic-independent on the command line, to give "
                "it its own coordinate as Pinocchio does)"
            )
        p_el, c_el = joint.find("parent"), joint.find("child")
        plink = p_el.get("link") if p_el is not None else None
        clink = c_el.get("link") if c_el is not None else None
        for role, lk in (("parent", plink), ("child", clink)):
            if lk not in links:
                raise URDFError(f"joint {jname!r}: {role} link {lk!r} is not a <link> of the file")
        if clink in parent_joint:
            raise UnsupportedFeatureError(
                f"joint {jname!r} closes a kinematic loop: link {clink!r} already has parent "
                f"joint {parent_joint[clink]!r}; closed chains are not supported by URDF trees"
            )
        parent_joint[clink] = jname
        children[plink].append(joint)

    roots = [name for name in links if name not in parent_joint]
    if len(roots) != 1:
        if not roots:
            raise UnsupportedFeatureError("every link has a parent joint: the joints form a loop")
        raise URDFError(f"URDF has {len(roots)} root links {roots}; expected exactly one")
    root_link = roots[0]

    joint_names: list[str] = []
    parent: list[int] = []
    xi: list[float] = []
    cont: list[bool] = []
    e: list[np.ndarray] = []
    O0: list[np.ndarray] = []  # joint points in the root frame at q = 0
    lower: list[float] = []
    upper: list[float] = []
    link_body: dict[str, int] = {}
    link_R0: dict[str, np.ndarray] = {}  # link frames in the root frame at q = 0
    link_p0: dict[str, np.ndarray] = {}

    # depth-first traversal; Pinocchio visits a link's child joints in byte order of their names
    def kids(lname: str) -> list[ET.Element]:
        return sorted(children[lname], key=lambda j: j.get("name").encode())

    link_body[root_link], link_R0[root_link], link_p0[root_link] = -1, np.eye(3), np.zeros(3)
    visited = 1
    stack = [(j, -1, np.eye(3), np.zeros(3)) for j in reversed(kids(root_link))]
    while stack:
        joint, body, R, p = stack.pop()
        jname, jtype = joint.get("name"), joint.get("type")
        Rj, pj = _origin(joint, f"joint {jname!r}")
        R_child, p_child = R @ Rj, p + R @ pj
        child_body = body
        if jtype != "fixed":
            axis = _vec(joint.find("axis"), "xyz", (1, 0, 0), f"joint {jname!r} axis")
            norm = float(np.linalg.norm(axis))
            if norm < 1e-12:
                raise URDFError(f"joint {jname!r}: axis {axis.tolist()} has zero length")
            child_body = len(joint_names)
            joint_names.append(jname)
            parent.append(body)
            xi.append(1.0 if jtype == "prismatic" else 0.0)
            cont.append(jtype == "continuous")
            e.append(R_child @ (axis / norm))
            O0.append(p_child)
            lim = joint.find("limit")
            lo = float(lim.get("lower", 0.0)) if lim is not None else 0.0
            hi = float(lim.get("upper", 0.0)) if lim is not None else 0.0
            if jtype == "continuous" or lim is None or lo >= hi:
                lo, hi = -math.inf, math.inf
            lower.append(lo)
            upper.append(hi)
        clink = joint.find("child").get("link")
        link_body[clink], link_R0[clink], link_p0[clink] = child_body, R_child, p_child
        visited += 1
        stack.extend((j, child_body, R_child, p_child) for j in reversed(kids(clink)))
    if visited != len(links):
        loop = sorted(parent_joint[lk] for lk in links if lk not in link_body)
        raise UnsupportedFeatureError(
            f"joints {loop} form a kinematic loop not connected to root link {root_link!r}; "
            "closed chains are not supported by URDF trees"
        )

    n = len(joint_names)
    if n == 0:
        raise UnsupportedFeatureError(
            f"URDF {robot.get('name')!r} has no moving joint (revolute, continuous or prismatic); "
            "the engine needs at least one coordinate"
        )
    O0a = np.array(O0, dtype=float).reshape(n, 3)
    parent_a = np.array(parent, dtype=int)
    m = np.zeros(n)
    mc = np.zeros((n, 3))
    J_O = np.zeros((n, 3, 3))  # second moments about the root origin, root axes, at q = 0
    for lname, body in link_body.items():
        if body < 0:
            continue
        mass, c, J = _inertial(links[lname])
        R0, p0 = link_R0[lname], link_p0[lname]
        c0 = p0 + R0 @ c
        m[body] += mass
        mc[body] += mass * c0
        J_O[body] += R0 @ J @ R0.T + mass * (c0 @ c0 * np.eye(3) - np.outer(c0, c0))
    C0 = np.where(m[:, None] > 0, mc / np.where(m > 0, m, 1.0)[:, None], O0a)
    J_C = J_O - m[:, None, None] * (
        np.einsum("ik,ik->i", C0, C0)[:, None, None] * np.eye(3) - np.einsum("ik,il->ikl", C0, C0)
    )
    parent_O = np.array([O0a[k] if k >= 0 else np.zeros(3) for k in parent_a]).reshape(n, 3)
    link_p = {
        lname: link_p0[lname] - (O0a[b] if b >= 0 else np.zeros(3))
        for lname, b in link_body.items()
    }
    return ChainData(
        name=robot.get("name", ""),
        joint_names=tuple(joint_names),
        parent=parent_a,
        xi=np.array(xi, dtype=float),
        continuous=np.array(cont, dtype=bool),
        e=np.array(e, dtype=float).reshape(n, 3),
        rho_ii=O0a - parent_O,
        rho=C0 - O0a,
        m=m,
        J_C=0.5 * (J_C + J_C.transpose(0, 2, 1)),
        lower=np.array(lower, dtype=float),
        upper=np.array(upper, dtype=float),
        root_link=root_link,
        link_body=link_body,
        link_R=link_R0,
        link_p=link_p,
    )
