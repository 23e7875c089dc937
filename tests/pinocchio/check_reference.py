#!/usr/bin/env python3
"""Checks of reference.py against physics that does not depend on it: conservation in
free flight, a pendulum's period and decay, the limit spring, and Pinocchio's own
integration of its own velocity coordinates.

Run: `python3 tests/pinocchio/check_reference.py` (prints one line per check and a
`N passed, N failed` summary; exits 1 if any failed). Also runs under pytest.
"""

import csv
import math
import os
import sys
import tempfile

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import reference  # noqa: E402

ROBOTS = os.path.join(HERE, "..", "robots")


def robot_file(name, **kw):
    with open(os.path.join(ROBOTS, name)) as f:
        return reference.Robot(
            f.read(),
            kw.get("gravity", 9.8),
            kw.get("stiffness", 0.0),
            kw.get("damping", 0.0),
            kw.get("armature", 0.0),
        )


def pendulum(length, mass, iyy, gravity=9.8, armature=0.0, friction=0.0, range_=(-3.0, 3.0)):
    """A fixed-base pendulum swinging about y, its bob `length` below the pivot."""
    text = f"""<robot name="pendulum">
  <link name="world"/>
  <joint name="mount" type="fixed"><parent link="world"/><child link="post"/></joint>
  <link name="post"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="bob"><inertial><origin xyz="0 0 {-length}"/><mass value="{mass}"/>
    <inertia ixx="{iyy}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{iyy}"/></inertial></link>
  <joint name="swing" type="revolute"><parent link="post"/><child link="bob"/>
    <axis xyz="0 1 0"/><limit lower="{range_[0]}" upper="{range_[1]}" effort="1" velocity="1"/>
    <dynamics damping="{friction}"/></joint>
</robot>"""
    return reference.Robot(text, gravity, 1000.0, 2.0, armature)


def run(robot, x, dt, steps, u=None):
    u = np.zeros(robot.nj) if u is None else u
    states = [x]
    for _ in range(steps):
        x = robot.step(x, u, dt)
        states.append(x)
    return states


def pin_state(robot, x):
    p, quat, q, v, w, dq = robot.split(x)
    qp, rot = robot.pinocchio_q(p, quat, q)
    return qp, robot.pinocchio_v(rot, v, w, dq)


def moving_tree(robot):
    """The tree in flight, turning and with every joint moving."""
    rng = np.random.default_rng(7)
    return robot.initial_state(
        [0.1, -0.2, 1.0],
        [0.3, -0.2, 0.5],
        list(rng.uniform(-1, 1, 3)),
        list(rng.uniform(-2, 2, 3)),
        {j["name"]: 0.1 * (i + 1) * (-1) ** i for i, j in enumerate(robot.joints)},
        {j["name"]: rng.uniform(-1, 1) for j in robot.joints},
    )


def test_momentum_is_conserved_in_free_flight():
    # No gravity: nothing outside the robot acts, whatever the joints' springs, friction
    # and armature do inside it.
    robot = robot_file("tree.urdf", gravity=0.0, stiffness=200.0, damping=2.0, armature=0.01)
    states = run(robot, moving_tree(robot), 1e-3, 500)

    def momentum(x):
        qp, vp = pin_state(robot, x)
        h = pin.computeCentroidalMomentum(robot.model, robot.data, qp, vp)
        return np.concatenate([h.linear, h.angular])

    start, end = momentum(states[0]), momentum(states[-1])
    assert np.abs(start).max() > 0.1, start
    # RK4 keeps it to its truncation error; a wrong frame conversion breaks it at O(1).
    assert np.abs(end - start).max() < 1e-6 * np.abs(start).max(), (start, end)


def test_energy_is_conserved_without_friction_and_limits():
    robot = robot_file("tree.urdf", gravity=9.8)
    for j in robot.joints:
        j["friction"] = 0.0
        j["range"] = (-math.inf, math.inf)

    def energy(x):
        qp, vp = pin_state(robot, x)
        return pin.computeKineticEnergy(
            robot.model, robot.data, qp, vp
        ) + pin.computePotentialEnergy(robot.model, robot.data, qp)

    states = run(robot, moving_tree(robot), 1e-3, 500)
    e0, e1 = energy(states[0]), energy(states[-1])
    assert abs(e1 - e0) < 1e-7 * max(1.0, abs(e0)), (e0, e1)


def zero_crossings(times, values):
    """The times at which `values` crosses zero going down, interpolated."""
    out = []
    for (t0, a), (t1, b) in zip(zip(times, values), zip(times[1:], values[1:])):
        if a > 0 >= b:
            out.append(t0 + (t1 - t0) * a / (a - b))
    return out


def test_a_pendulum_swings_at_its_small_angle_period():
    length, mass, iyy, armature, g = 0.5, 2.0, 0.01, 0.03, 9.8
    robot = pendulum(length, mass, iyy, g, armature)
    x0 = robot.initial_state([0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], {"swing": 0.01}, {})
    dt = 1e-3
    states = run(robot, x0, dt, 5000)
    q = [robot.split(x)[2][0] for x in states]
    down = zero_crossings([i * dt for i in range(len(q))], q)
    measured = (down[-1] - down[0]) / (len(down) - 1)
    # Physical pendulum with the rotor's armature: I θ'' = -m g l θ.
    expected = 2 * math.pi * math.sqrt((iyy + mass * length**2 + armature) / (mass * g * length))
    assert abs(measured - expected) < 1e-4 * expected, (measured, expected)


def test_viscous_friction_damps_a_pendulum_at_its_rate():
    length, mass, iyy, friction, g = 0.5, 2.0, 0.01, 0.05, 9.8
    robot = pendulum(length, mass, iyy, g, friction=friction)
    x0 = robot.initial_state([0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], {"swing": 0.01}, {})
    dt = 1e-3
    states = run(robot, x0, dt, 4000)
    q = np.array([robot.split(x)[2][0] for x in states])
    inertia = iyy + mass * length**2
    # θ = θ0 e^{-βt} (cos ωd t + β/ωd sin ωd t), β = b / 2I.
    beta = friction / (2 * inertia)
    wd = math.sqrt(mass * g * length / inertia - beta**2)
    t = np.arange(len(q)) * dt
    expected = 0.01 * np.exp(-beta * t) * (np.cos(wd * t) + beta / wd * np.sin(wd * t))
    assert np.abs(q - expected).max() < 2e-6, np.abs(q - expected).max()


def test_the_limit_spring_and_damper_act_beyond_the_range():
    robot = pendulum(0.5, 2.0, 0.01, gravity=0.0, range_=(-0.5, 0.5))
    inertia = 0.01 + 2.0 * 0.25
    for q, dq, expected in [
        (0.6, 0.3, (-1000.0 * 0.1 - 2.0 * 0.3) / inertia),
        (-0.7, -0.1, (-1000.0 * -0.2 - 2.0 * -0.1) / inertia),
        (0.4, 0.3, 0.0),
    ]:
        x = robot.join(None, None, np.array([q]), None, None, np.array([dq]))
        ddq = robot.derivative(x, np.zeros(1))[1]
        assert abs(ddq - expected) < 1e-9 * max(1.0, abs(expected)), (q, ddq, expected)


def test_world_frame_coordinates_follow_pinocchios_own_integration():
    # Pinocchio's integration of its local-frame velocity by tiny semi-implicit Euler
    # steps (pin.integrate moves the free flyer along the body twist) converges to the
    # same motion as reference.py's RK4 in world-frame coordinates.
    robot = robot_file("tree.urdf", gravity=9.8, armature=0.01)
    for j in robot.joints:
        j["range"] = (-math.inf, math.inf)
    x0 = moving_tree(robot)
    duration = 0.05
    x = run(robot, x0, 1e-3, round(duration / 1e-3))[-1]
    qp, vp = pin_state(robot, x0)
    h = 1e-6
    for _ in range(round(duration / h)):
        p, quat, q, v, w, dq = robot.split(robot_state(robot, qp, vp))
        a = pin.aba(robot.model, robot.data, qp, vp, robot.torque(q, dq, np.zeros(robot.nj)))
        vp = vp + a * h
        qp = pin.integrate(robot.model, qp, vp * h)
    ours = x
    theirs = robot_state(robot, qp, vp)
    quat_sign = np.sign(ours[3:7].dot(theirs[3:7]))
    theirs[3:7] *= quat_sign
    assert np.abs(ours - theirs).max() < 1e-4, np.abs(ours - theirs)


def robot_state(robot, qp, vp):
    """egc's state vector of Pinocchio's (q, v)."""
    quat = pin.Quaternion(qp[6], qp[3], qp[4], qp[5]).normalized()
    rot = quat.toRotationMatrix()
    q, dq = [], []
    for j in robot.joints:
        if j["circle"]:
            q.append(math.atan2(qp[j["idx_q"] + 1], qp[j["idx_q"]]))
        else:
            q.append(qp[j["idx_q"]])
        dq.append(vp[j["idx_v"]])
    return robot.join(
        qp[0:3].copy(),
        np.array([quat.w, quat.x, quat.y, quat.z]),
        np.array(q),
        rot @ vp[0:3],
        rot @ vp[3:6],
        np.array(dq),
    )


def test_the_root_rpy_is_urdfs_fixed_axis_roll_pitch_yaw():
    robot = robot_file("tree.urdf")
    r, p, y = 0.3, -0.4, 0.5
    x = robot.initial_state([0, 0, 0], [r, p, y], [0, 0, 0], [0, 0, 0], {}, {})
    quat = x[3:7]
    rot = pin.Quaternion(quat[0], quat[1], quat[2], quat[3]).toRotationMatrix()

    def rx(a):
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    def ry(a):
        return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])

    def rz(a):
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])

    assert np.abs(rot - rz(y) @ ry(p) @ rx(r)).max() < 1e-12


def test_the_csv_has_egcs_column_names_and_a_row_per_step():
    with tempfile.TemporaryDirectory() as tmp:
        torques = os.path.join(tmp, "u.csv")
        with open(torques, "w") as f:
            f.write("t,hip_l.u,knee_r.u\n")
            for i in range(10):
                f.write(f"{i * 0.001},1.0,-0.5\n")
        out = os.path.join(tmp, "out.csv")
        reference.main(
            [os.path.join(ROBOTS, "tree.urdf"), "--dt", "0.001", "--duration", "0.01",
             "--torques", torques, "--out", out, "--root-xyz", "0 0 1"]
        )
        with open(out) as f:
            rows = list(csv.reader(f))
    header = rows[0]
    joints = ["hip_l", "knee_l", "hip_r", "knee_r", "neck_turn", "head_lift"]
    links = ["torso", "thigh_l", "shank_l", "thigh_r", "shank_r", "neck", "head", "visor"]
    assert header == ["t"] + [f"{j}.q" for j in joints] + [
        f"{l}.{c}" for l in links for c in "xyz"
    ], header
    assert len(rows) == 1 + 11
    assert float(rows[1][0]) == 0.0 and abs(float(rows[-1][0]) - 0.01) < 1e-12
    # The torso's centre of mass at t = 0: the root at (0, 0, 1), the com 0.05 up.
    torso = header.index("torso.z")
    assert abs(float(rows[1][torso]) - 1.05) < 1e-12
    # hip_l is driven forward, knee_r backward.
    assert float(rows[-1][header.index("hip_l.q")]) > 0
    assert float(rows[-1][header.index("knee_r.q")]) < 0


def main():
    checks = [(n, f) for n, f in sorted(globals().items()) if n.startswith("test_")]
    failed = 0
    for name, check in checks:
        try:
            check()
            print(f"ok   {name}")
        except Exception as e:  # a crash is a failure too
            failed += 1
            print(f"FAIL {name}: {e}")
    print(f"{len(checks) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
