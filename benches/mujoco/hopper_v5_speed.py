#!/usr/bin/env python3
"""One Hopper-v5 episode in `egc simulate` against a bare `mujoco.rollout` of the same
controls, side by side.

Usage:
    hopper_v5_speed.py --egc EGC [--file F.egraph] [--seed S] [--repeat N]

`EGC simulate F --seed S --out CSV` runs the episode once for its controls: the CSV's
first row is the initial state (every joint's q and dq, all of qpos and qvel), and row
k + 1's `JOINT.u` is the torque held over control step k, gear x ctrl. MuJoCo then runs
the same episode in `mujoco.rollout` (C++, one thread, no Python per step): the model
loaded from the same file, set to that state, and stepped frame_skip (4) times per
control with that ctrl. Both are timed as CPU seconds, the best of N:

- egc: the whole `EGC simulate F --seed S` process (reading and checking the file,
  loading the model, the dispatcher, every step, the summary), without `--out`;
- MuJoCo: the model's loading plus the rollout, and the rollout alone.

It also says whether the two ended in the same state (the rollout replays egc's
controls, so the final qpos must agree to rounding). Needs numpy and MuJoCo 3.17.0 (the
Python of `scripts/mujoco-setup.sh`, `$EGC_MUJOCO_PYTHON`).
"""

import argparse
import csv
import os
import resource
import subprocess
import tempfile
import time

import mujoco
import numpy as np
from mujoco import rollout

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
QPOS = ["rootx", "rootz", "rooty", "thigh_joint", "leg_joint", "foot_joint"]
MOTORS = ["thigh_joint", "leg_joint", "foot_joint"]
FRAME_SKIP = 4


def child_cpu(cmd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--egc", default="egc")
    p.add_argument("--file", default=os.path.join(ROOT, "examples/mujoco/hopper-v5.learned.egraph"))
    p.add_argument("--seed", default="1")
    p.add_argument("--repeat", type=int, default=10)
    args = p.parse_args()
    xml = os.path.join(os.path.dirname(os.path.abspath(args.file)), "hopper.xml")

    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run.csv")
        subprocess.run(
            [args.egc, "simulate", args.file, "--seed", args.seed, "--out", out],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        with open(out, newline="") as f:
            rows = list(csv.DictReader(f))
    steps = len(rows) - 1
    egc = min(
        child_cpu([args.egc, "simulate", args.file, "--seed", args.seed])
        for _ in range(args.repeat)
    )

    def load():
        m = mujoco.MjModel.from_xml_path(xml)
        d = mujoco.MjData(m)
        d.qpos[:] = [float(rows[0][f"{j}.q"]) for j in QPOS]
        d.qvel[:] = [float(rows[0][f"{j}.dq"]) for j in QPOS]
        mujoco.mj_forward(m, d)
        return m, d

    m, d = load()
    gears = m.actuator_gear[:, 0]
    ctrl = np.array([[float(r[f"{j}.u"]) for j in MOTORS] for r in rows[1:]]) / gears
    ctrl = np.repeat(ctrl, FRAME_SKIP, axis=0)

    def run(m, d):
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        state = np.zeros(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, state, spec)
        states, _ = rollout.rollout(m, mujoco.MjData(m), state[None, :], ctrl[None, :, :])
        return states[0, -1, 1 : 1 + m.nq]

    with_load, bare = float("inf"), float("inf")
    for _ in range(args.repeat):
        start = time.process_time()
        m, d = load()
        final = run(m, d)
        with_load = min(with_load, time.process_time() - start)
        start = time.process_time()
        run(m, d)
        bare = min(bare, time.process_time() - start)
    ours = np.array([float(rows[-1][f"{j}.q"]) for j in QPOS])
    agree = np.max(np.abs(final - ours))

    print(f"one Hopper-v5 episode: {steps} control steps, {steps * FRAME_SKIP} MuJoCo steps (seed {args.seed})")
    print(f"CPU seconds, best of {args.repeat}:")
    print(f"  egc simulate (whole process)       {egc * 1e3:8.2f} ms")
    print(f"  MuJoCo: load the model + rollout   {with_load * 1e3:8.2f} ms   egc / this {egc / with_load:5.2f}x")
    print(f"  MuJoCo: rollout alone              {bare * 1e3:8.2f} ms   egc / this {egc / bare:5.2f}x")
    print(f"final qpos agree to {agree:.1e}")


if __name__ == "__main__":
    main()
