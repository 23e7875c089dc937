#!/usr/bin/env python3
"""Reference motion of a URDF robot, computed with Pinocchio, to cross-check egc's
simulator on the same robot, torques and integrator.

Usage:
    reference.py ROBOT.urdf --dt 0.001 --duration 1.0 [--torques U.csv] [--out OUT.csv]
        [--root-xyz "X Y Z"] [--root-rpy "R P Y"]
        [--root-velocity "VX VY VZ"] [--root-omega "WX WY WZ"]
        [--q0 JOINT=VALUE ...] [--dq0 JOINT=VALUE ...]
        [--gravity 9.8] [--limit-stiffness K] [--limit-damping D] [--armature A]

Input: the torque CSV has one column `JOINT.u` per moving joint that is driven (a joint
without a column gets no torque; other columns, such as `t`, are ignored) and one row
per step of `dt`; row i is held constant over the step from t = i dt to (i + 1) dt.

Output (CSV, `--out` or standard output): one row at t = 0, then one after each step.
    t           time [s]
    JOINT.q     the position of each moving joint [rad or m], in the file's joint order
    LINK.x      the world position of each link's centre of mass [m], for every link
    LINK.y      with an `<inertial>`, in the file's link order (a link without one is
    LINK.z      merged into its parent by egc and has no columns)
Numbers are written with 17 significant digits.

The model is egc's reading of the URDF (see `egc::urdf`):
- the base floats (Pinocchio's free flyer at the root link) unless the root link is
  `world` without `<inertial>`: then the robot is bolted to the world (no free flyer);
- joint axes are normalised; revolute and prismatic joints are limited to
  `<limit lower upper>`: outside the range a spring and damper act,
  tau = -K (q - bound) - D dq (K = --limit-stiffness, D = --limit-damping);
  continuous joints are unlimited;
- `<dynamics damping>` is viscous friction, tau = -damping dq, everywhere;
- every moving joint has the armature --armature (`model.armature`);
- gravity --gravity [m/s^2] along -z; no contact.
Initial state: the root frame at --root-xyz with orientation --root-rpy (URDF's fixed-axis
roll, pitch, yaw), root velocities in the world frame (a fixed base ignores these four:
the joint from `world` places it), joints at --q0 (default: the in-range value nearest to
zero) with rates --dq0 (default 0).

Integration: the classic RK4 step egc takes, on egc's state vector in world-frame
coordinates: root frame origin p, unit quaternion (w, x, y, z), joint positions, root
origin velocity v and angular velocity w in world axes, joint rates; the quaternion is
renormalised after each step. Pinocchio's free-flyer velocity is in the root's local
frame, so each stage converts: v_local = R^T v, w_local = R^T w, and back for the
accelerations, dv/dt = R (a_lin + w_local x v_local), dw/dt = R a_ang; the quaternion
moves by dq/dt = 1/2 (0, w) (x) q.

Needs numpy and Pinocchio (`pip install pin`).
"""

import argparse
import csv
import math
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

MOVING = ("revolute", "continuous", "prismatic")


class Robot:
    """A URDF file read the way egc reads it, with its Pinocchio model."""

    def __init__(self, urdf_text, gravity, stiffness, damping, armature):
        root = ET.fromstring(urdf_text)
        # Pinocchio reads the axis as written; egc normalises it.
        for axis in root.iter("axis"):
            xyz = np.array([float(w) for w in axis.get("xyz", "1 0 0").split()])
            norm = np.linalg.norm(xyz)
            if norm > 0:
                axis.set("xyz", " ".join(repr(float(c)) for c in xyz / norm))
        # Contact geometry plays no part (no contact here), and Pinocchio's URDF reader
        # does not know every shape egc does (capsules): leave it out.
        for link in root.findall("link"):
            for body in link.findall("collision") + link.findall("visual"):
                link.remove(body)
        links = root.findall("link")
        joints = root.findall("joint")
        children = {j.find("child").get("link") for j in joints}
        roots = [l for l in links if l.get("name") not in children]
        if len(roots) != 1:
            raise SystemExit(f"expected one root link, found {[l.get('name') for l in roots]}")
        self.floating = not (roots[0].get("name") == "world" and roots[0].find("inertial") is None)
        text = ET.tostring(root, encoding="unicode")
        if self.floating:
            self.model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
        else:
            self.model = pin.buildModelFromXML(text)
        self.model.gravity.linear = np.array([0.0, 0.0, -gravity])
        self.data = self.model.createData()

        # The moving joints, in file order, with egc's parameters.
        self.joints = []
        for j in joints:
            kind = j.get("type")
            if kind not in MOVING:
                continue
            name = j.get("name")
            jid = self.model.getJointId(name)
            if jid >= self.model.njoints:
                raise SystemExit(f"Pinocchio has no joint `{name}`")
            jm = self.model.joints[jid]
            limit = j.find("limit")
            if kind == "continuous":
                lo, hi = -math.inf, math.inf
            else:
                lo = float(limit.get("lower", "0")) if limit is not None else 0.0
                hi = float(limit.get("upper", "0")) if limit is not None else 0.0
            dyn = j.find("dynamics")
            friction = float(dyn.get("damping", "0")) if dyn is not None else 0.0
            self.joints.append(
                {
                    "name": name,
                    "idx_q": jm.idx_q,
                    "idx_v": jm.idx_v,
                    # A continuous joint is (cos q, sin q) in Pinocchio's configuration.
                    "circle": jm.nq == 2,
                    "range": (lo, hi),
                    "friction": friction,
                }
            )
            self.model.armature[jm.idx_v] = armature
        self.stiffness = stiffness
        self.damping = damping

        # The links with mass: their frames and centres of mass (link frame).
        self.links = []
        for l in links:
            inertial = l.find("inertial")
            if inertial is None:
                continue
            origin = inertial.find("origin")
            com = [0.0, 0.0, 0.0]
            if origin is not None and origin.get("xyz"):
                com = [float(w) for w in origin.get("xyz").split()]
            self.links.append(
                {
                    "name": l.get("name"),
                    "frame": self.model.getFrameId(l.get("name")),
                    "com": np.array(com),
                }
            )
        self.nj = len(self.joints)

    # ---- egc's state vector ----
    # floating: [p (3), quat w x y z (4), q (nj), v (3), w (3), dq (nj)]
    # fixed:    [q (nj), dq (nj)]

    def split(self, x):
        """(p, quat, q, v, w, dq) of a state; p, quat, v, w are None for a fixed base."""
        n = self.nj
        if self.floating:
            return x[0:3], x[3:7], x[7 : 7 + n], x[7 + n : 10 + n], x[10 + n : 13 + n], x[13 + n :]
        return None, None, x[:n], None, None, x[n:]

    def join(self, p, quat, q, v, w, dq):
        if self.floating:
            return np.concatenate([p, quat, q, v, w, dq])
        return np.concatenate([q, dq])

    def pinocchio_q(self, p, quat, q):
        """Pinocchio's configuration (and the root rotation R) of egc's positions."""
        qp = pin.neutral(self.model)
        rot = np.eye(3)
        if self.floating:
            u = quat / np.linalg.norm(quat)
            qp[0:3] = p
            qp[3:7] = [u[1], u[2], u[3], u[0]]  # Pinocchio stores x y z w
            rot = pin.Quaternion(u[0], u[1], u[2], u[3]).toRotationMatrix()
        for j, qj in zip(self.joints, q):
            if j["circle"]:
                qp[j["idx_q"]] = math.cos(qj)
                qp[j["idx_q"] + 1] = math.sin(qj)
            else:
                qp[j["idx_q"]] = qj
        return qp, rot

    def pinocchio_v(self, rot, v, w, dq):
        vp = np.zeros(self.model.nv)
        if self.floating:
            vp[0:3] = rot.T @ v
            vp[3:6] = rot.T @ w
        for j, dqj in zip(self.joints, dq):
            vp[j["idx_v"]] = dqj
        return vp

    def torque(self, q, dq, u):
        """Pinocchio's tau: the applied torques, the limit springs, the friction."""
        tau = np.zeros(self.model.nv)
        for j, qj, dqj, uj in zip(self.joints, q, dq, u):
            lo, hi = j["range"]
            t = uj - j["friction"] * dqj
            if qj < lo:
                t += -self.stiffness * (qj - lo) - self.damping * dqj
            elif qj > hi:
                t += -self.stiffness * (qj - hi) - self.damping * dqj
            tau[j["idx_v"]] = t
        return tau

    def derivative(self, x, u):
        """dx/dt in egc's coordinates."""
        p, quat, q, v, w, dq = self.split(x)
        qp, rot = self.pinocchio_q(p, quat, q)
        vp = self.pinocchio_v(rot, v, w, dq)
        a = pin.aba(self.model, self.data, qp, vp, self.torque(q, dq, u))
        ddq = np.array([a[j["idx_v"]] for j in self.joints])
        if not self.floating:
            return self.join(None, None, dq, None, None, ddq)
        v_local, w_local = vp[0:3], vp[3:6]
        dv = rot @ (a[0:3] + np.cross(w_local, v_local))
        dw = rot @ a[3:6]
        qw, qv = quat[0], quat[1:4]
        dquat = np.concatenate([[-0.5 * w.dot(qv)], 0.5 * (w * qw + np.cross(w, qv))])
        return self.join(v, dquat, dq, dv, dw, ddq)

    def step(self, x, u, h):
        """One RK4 step of h with u held, quaternion renormalised (egc's step)."""
        k1 = self.derivative(x, u)
        k2 = self.derivative(x + k1 * (h / 2), u)
        k3 = self.derivative(x + k2 * (h / 2), u)
        k4 = self.derivative(x + k3 * h, u)
        nxt = x + (k1 + 2 * (k2 + k3) + k4) * (h / 6)
        if self.floating:
            nxt[3:7] /= np.linalg.norm(nxt[3:7])
        return nxt

    def coms(self, x):
        """World positions of the links' centres of mass."""
        p, quat, q, _, _, _ = self.split(x)
        qp, _ = self.pinocchio_q(p, quat, q)
        pin.framesForwardKinematics(self.model, self.data, qp)
        return [self.data.oMf[l["frame"]].act(l["com"]) for l in self.links]

    def initial_state(self, xyz, rpy, velocity, omega, q0, dq0):
        q = []
        for j in self.joints:
            lo, hi = j["range"]
            q.append(q0.pop(j["name"], min(max(0.0, lo), hi)))
        dq = [dq0.pop(j["name"], 0.0) for j in self.joints]
        unknown = sorted(set(q0) | set(dq0))
        if unknown:
            raise SystemExit(f"no moving joint called {', '.join(unknown)}")
        # URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
        rot = pin.rpy.rpyToMatrix(*rpy)
        quat = pin.Quaternion(rot)
        return self.join(
            np.array(xyz, dtype=float),
            np.array([quat.w, quat.x, quat.y, quat.z]),
            np.array(q, dtype=float),
            np.array(velocity, dtype=float),
            np.array(omega, dtype=float),
            np.array(dq, dtype=float),
        )

    def header(self):
        cols = ["t"] + [f"{j['name']}.q" for j in self.joints]
        for l in self.links:
            cols += [f"{l['name']}.x", f"{l['name']}.y", f"{l['name']}.z"]
        return cols

    def row(self, t, x):
        _, _, q, _, _, _ = self.split(x)
        values = [t] + list(q)
        for c in self.coms(x):
            values += list(c)
        return values


def read_torques(path, robot, steps):
    """The torque of each moving joint at each step (`JOINT.u` columns, 0 if absent)."""
    u = np.zeros((steps, robot.nj))
    if path is None:
        return u
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if len(rows) < steps:
        raise SystemExit(f"{path}: {len(rows)} rows of torques for {steps} steps")
    for i, j in enumerate(robot.joints):
        column = f"{j['name']}.u"
        if rows and column in rows[0]:
            u[:, i] = [float(r[column]) for r in rows[:steps]]
    return u


def simulate(robot, x0, torques, dt, steps):
    """The rows of the output: t = 0, then after each step."""
    x = x0
    rows = [robot.row(0.0, x)]
    for i in range(steps):
        x = robot.step(x, torques[i], dt)
        rows.append(robot.row((i + 1) * dt, x))
    return rows


def vector(text):
    values = [float(w) for w in text.split()]
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected 3 numbers, got `{text}`")
    return values


def assignments(items):
    out = {}
    for item in items or []:
        name, _, value = item.partition("=")
        out[name] = float(value)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("urdf")
    ap.add_argument("--dt", type=float, required=True)
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--torques")
    ap.add_argument("--out")
    ap.add_argument("--root-xyz", type=vector, default=[0.0, 0.0, 0.0])
    ap.add_argument("--root-rpy", type=vector, default=[0.0, 0.0, 0.0])
    ap.add_argument("--root-velocity", type=vector, default=[0.0, 0.0, 0.0])
    ap.add_argument("--root-omega", type=vector, default=[0.0, 0.0, 0.0])
    ap.add_argument("--q0", nargs="*", metavar="JOINT=VALUE")
    ap.add_argument("--dq0", nargs="*", metavar="JOINT=VALUE")
    ap.add_argument("--gravity", type=float, default=9.8)
    ap.add_argument("--limit-stiffness", type=float, default=0.0)
    ap.add_argument("--limit-damping", type=float, default=0.0)
    ap.add_argument("--armature", type=float, default=0.0)
    args = ap.parse_args(argv)

    with open(args.urdf) as f:
        text = f.read()
    robot = Robot(text, args.gravity, args.limit_stiffness, args.limit_damping, args.armature)
    steps = round(args.duration / args.dt)
    torques = read_torques(args.torques, robot, steps)
    x0 = robot.initial_state(
        args.root_xyz,
        args.root_rpy,
        args.root_velocity,
        args.root_omega,
        assignments(args.q0),
        assignments(args.dq0),
    )
    rows = simulate(robot, x0, torques, args.dt, steps)
    out = open(args.out, "w", newline="") if args.out else sys.stdout
    try:
        w = csv.writer(out, lineterminator="\n")
        w.writerow(robot.header())
        for r in rows:
            w.writerow([f"{v:.17g}" for v in r])
    finally:
        if args.out:
            out.close()


if __name__ == "__main__":
    main()
