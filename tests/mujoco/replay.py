"""Replay an `egc simulate --out` run of Hopper-v5 in Gymnasium's own `Hopper-v5`.

Usage: replay.py TRAJECTORY.csv

The trajectory's first row is egc's initial state (every joint's `q` and `dq`: for the
hopper, all of qpos and qvel), which `set_state` gives the env after its reset; each
later row's `JOINT.u` is the torque egc held over the step before it, gear x the ctrl
applied, so row k + 1 gives the action of step k. The env is stepped with those actions
until it terminates or the rows end, and its return (the sum of its rewards), the same
sum without the healthy reward (its `info["reward_survive"]`) and its step count are
printed as JSON, the sums with every digit (`repr`).
"""

import csv
import json
import sys

import gymnasium as gym
import numpy as np

QPOS = ["rootx", "rootz", "rooty", "thigh_joint", "leg_joint", "foot_joint"]
MOTORS = ["thigh_joint", "leg_joint", "foot_joint"]


def main(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    env = gym.make("Hopper-v5")
    env.reset(seed=0)
    base = env.unwrapped
    gears = base.model.actuator_gear[:, 0]
    qpos = np.array([float(rows[0][f"{j}.q"]) for j in QPOS])
    qvel = np.array([float(rows[0][f"{j}.dq"]) for j in QPOS])
    base.set_state(qpos, qvel)
    total, unhealthy, steps, terminated = 0.0, 0.0, 0, False
    for row in rows[1:]:
        action = np.array([float(row[f"{j}.u"]) for j in MOTORS]) / gears
        _, reward, terminated, _, info = env.step(action)
        total += reward
        unhealthy += info["reward_forward"] + info["reward_ctrl"]
        steps += 1
        if terminated:
            break
    print(
        json.dumps(
            {
                "return": repr(float(total)),
                "return_without_healthy": repr(float(unhealthy)),
                "steps": steps,
                "terminated": bool(terminated),
            }
        )
    )


if __name__ == "__main__":
    main(sys.argv[1])
