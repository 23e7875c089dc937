#!/usr/bin/env python3
"""egc's simulator against MuJoCo on the hopper: first that hopper.xml is the same
robot, then how long each takes for the same simulated time.

Usage:
    compare.py check  --egc EGC            the same motion, or exit 1
    compare.py time   --egc EGC [--repeat N] [--seconds S]
                                          CPU time per simulated second, both simulators

check: `EGC simulate flight.egraph --out CSV` (the hopper in the air, driven by pulses);
hopper.xml starts from the CSV's first row and is driven by its `JOINT.u` columns (the
row at t_(i+1) holds the torque of the step from t_i, the classic RK4 step of both);
every joint angle, L0's centre and the robot's centre of mass must agree to 1e-8.
MuJoCo's joint limits are constraints, egc's are springs outside the range: the pulses
keep every joint inside it, and the check turns MuJoCo's limits off, so neither acts.

time: both simulators run S simulated seconds (20 by default) of
- "flight": the hopper falling from rest, no ground, no torque (egc's criterion benchmark
  `run/free_flight_20s` does the same);
- "floor": the hopper dropped onto a rigid floor (egc `ground = floor`, MuJoCo a plane),
- "pulses": flight.egraph (its end node stops it at 2 s), MuJoCo driven by egc's torques.
egc runs as `EGC simulate` (the whole command: reading, checking, the dispatcher, the
summary) with `--duration S`; its time is the child's CPU time (user + system), the best
of N. MuJoCo runs in `mujoco.rollout` (C++, one thread, no Python per step); its time is
the CPU time of that call, the best of N. MuJoCo is timed with its limits on (the same
model) and off (its fastest).

Needs numpy and MuJoCo (`pip install mujoco`).
"""

import argparse
import csv
import os
import resource
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
from mujoco import rollout

HERE = os.path.dirname(os.path.abspath(__file__))
JOINTS = ("J1", "J2", "J3")


def model(floor=False, limits=True):
    """hopper.xml, with a floor (a plane at z = 0) if asked."""
    root = ET.parse(os.path.join(HERE, "hopper.xml")).getroot()
    if floor:
        plane = ET.SubElement(root.find("worldbody"), "geom")
        plane.attrib.update(
            name="floor", type="plane", size="0 0 1", contype="0", conaffinity="1"
        )
    m = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    if not limits:
        m.jnt_limited[:] = 0
    return m


def run_egc(egc, egraph, extra=()):
    """`egc simulate` with a trajectory; (rows as dicts, the child's CPU seconds)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run.csv")
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run(
            [egc, "simulate", egraph, "--out", out, *extra],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        with open(out, newline="") as f:
            rows = list(csv.DictReader(f))
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return rows, cpu


def time_egc(egc, egraph, seconds):
    """The child's CPU time of `egc simulate --duration S`, without writing a CSV."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(
        [egc, "simulate", egraph, "--duration", str(seconds)],
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def initial(m, row):
    """MuJoCo's state of a CSV row (the hopper at rest in the x-z plane)."""
    d = mujoco.MjData(m)
    d.qpos[0:3] = [float(row["L0.x"]), float(row["L0.y"]), float(row["L0.z"])]
    # L0 turns about y only: R13 = sin(theta), R33 = cos(theta).
    theta = np.arctan2(float(row["L0.R13"]), float(row["L0.R33"]))
    d.qpos[3:7] = [np.cos(theta / 2), 0.0, np.sin(theta / 2), 0.0]
    for k, j in enumerate(JOINTS):
        d.qpos[7 + k] = float(row[f"{j}.q"])
    mujoco.mj_forward(m, d)
    return d


def check(args):
    rows, _ = run_egc(args.egc, os.path.join(HERE, "flight.egraph"))
    m = model(limits=False)
    if abs(m.opt.timestep - (float(rows[1]["t"]) - float(rows[0]["t"]))) > 1e-12:
        sys.exit("hopper.xml's timestep is not flight.egraph's dt")
    d = initial(m, rows[0])
    l0 = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "L0")
    worst = {}

    def compare(row):
        pairs = [(f"{j}.q", d.qpos[7 + k]) for k, j in enumerate(JOINTS)]
        pairs += [(f"L0.{a}", d.xipos[l0][i]) for i, a in enumerate("xyz")]
        pairs += [(f"com.{a}", d.subtree_com[l0][i]) for i, a in enumerate("xyz")]
        for name, value in pairs:
            worst[name] = max(worst.get(name, 0.0), abs(float(row[name]) - value))

    compare(rows[0])
    for row in rows[1:]:
        d.ctrl[:] = [float(row[f"{j}.u"]) for j in JOINTS]
        mujoco.mj_step(m, d)
        compare(row)
    moved = max(abs(float(r["J2.q"]) - float(rows[0]["J2.q"])) for r in rows)
    print(f"{len(rows) - 1} steps of {m.opt.timestep} s; the knee moved {moved:.3f} rad")
    for name, err in worst.items():
        print(f"  {name:6} max |egc - MuJoCo| = {err:.2e}")
    if max(worst.values()) > 1e-8:
        sys.exit("egc and MuJoCo disagree by more than 1e-8")
    print("egc and MuJoCo agree to 1e-8")


def time_mujoco(m, d0, ctrl, repeat):
    """Best CPU seconds of one `rollout` from d0 with the controls `ctrl` (steps x nu)."""
    state = np.zeros(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(m, d0, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    d = mujoco.MjData(m)
    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        rollout.rollout(m, d, state[None, :], ctrl[None, :, :])
        best = min(best, time.process_time() - start)
    return best


def worlds(seconds):
    """The egc files of the timed runs, written to a temporary directory."""
    common = "start Es;\nend Ee when t > 1e9;\nEs -> Ee;\n"
    return {
        "flight": f"world hopper {{ dt = 0.001; duration = {seconds}; ground = none; }}\n" + common,
        "floor": f"world hopper {{ dt = 0.001; duration = {seconds}; ground = floor; }}\n" + common,
    }


def timing(args):
    steps = round(args.seconds / 0.001)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in worlds(args.seconds).items():
            path = os.path.join(tmp, f"{name}.egraph")
            with open(path, "w") as f:
                f.write(text)
            egc = min(time_egc(args.egc, path, args.seconds) for _ in range(args.repeat))
            for limits in (True, False):
                m = model(floor=name == "floor", limits=limits)
                d = mujoco.MjData(m)
                mujoco.mj_forward(m, d)
                zero = np.zeros((steps, m.nu))
                mj = time_mujoco(m, d, zero, args.repeat)
                rows.append((name, args.seconds, limits, egc, mj))
    # flight.egraph for S seconds: the pulses act in its first half second, the
    # dispatcher runs throughout; MuJoCo gets egc's torques.
    pulses = os.path.join(HERE, "flight.egraph")
    flight, _ = run_egc(args.egc, pulses, ["--duration", str(args.seconds)])
    egc = min(time_egc(args.egc, pulses, args.seconds) for _ in range(args.repeat))
    ctrl = np.array([[float(r[f"{j}.u"]) for j in JOINTS] for r in flight[1:]])
    for limits in (True, False):
        m = model(limits=limits)
        d = initial(m, flight[0])
        # The file's end node stops it at 2 s, whatever the time limit.
        span = len(ctrl) * m.opt.timestep
        rows.append(("pulses", span, limits, egc, time_mujoco(m, d, ctrl, args.repeat)))
    print(f"CPU time per simulated second (best of {args.repeat}; dt = 1 ms, RK4)")
    print(f"{'run':8} {'MuJoCo limits':14} {'egc simulate':>13} {'MuJoCo rollout':>15} {'egc/MuJoCo':>11}")
    for name, span, limits, egc, mj in rows:
        print(
            f"{name:8} {'on' if limits else 'off':14} {egc / span * 1e3:10.2f} ms "
            f"{mj / span * 1e3:12.2f} ms {egc / mj:10.2f}x"
        )


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=["check", "time"])
    p.add_argument("--egc", default="egc", help="the egc binary (default: egc on PATH)")
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--seconds", type=float, default=20.0)
    args = p.parse_args()
    check(args) if args.what == "check" else timing(args)


if __name__ == "__main__":
    main()
