#!/usr/bin/env python3
"""Judges a lasting trampoline hop (such as docs/results/hop-on/hop_on.egraph) from
`egc simulate --out` alone, independently of egc's own motion report.

    scripts/hop-on-runs.py EGC EXPERIMENT_DIR      every run of an `egc learn` experiment
    scripts/hop-on-runs.py EGC FILE [PARAMS]       one file (and its parameters)

EGC is the egc binary (e.g. target/release/egc). For an experiment it takes each run's
best candidate from `runs/run-NN.evals.csv`, runs it with `egc simulate FILE --params P
--out CSV`, and reads the table: the centre of mass, the body's span and the trunk's
pitch from the base pose and the joint angles (planar forward kinematics with Table E.1's
lengths and masses, not the simulator's `com.*`), each link's contact column, and the
joint angles against Table E.2's ranges. A flight is a stretch of rows after the first
landing in which no link touches (every such stretch, a skip of the foot included); it is
a clean hop when it lasts at least 0.3 s, the centre of mass rises at least 0.1 m above
its take-off, and at the apex L0.R33 >= 0.9 and the span (top of L0 to the tip of L3) is
at least 1.5 m; it lands on the foot alone when no link but L3 touched from the
touch-down before it (or the first landing) to its take-off. Only flights that end in a
touch-down count. The run's figure is its longest streak of consecutive clean hops
landed on the foot alone (joints never more than 0.3 rad past their ranges); a run
succeeds with at least 10.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

MASS = [2.75, 2.10, 2.10, 1.20]
LENGTH = [0.25, 0.70, 0.70, 0.40]
RANGE = [(-math.pi / 2, 0.0), (math.pi / 15, 11.5 * math.pi / 15), (-5 * math.pi / 6, 0.0)]
HOPS = 10


def forward(r):
    """(com.x, com.z, span) from L0's pose and the joint angles."""
    phi = math.atan2(r["L0.R13"], r["L0.R33"])
    top = (r["L0.x"] + math.sin(phi) * LENGTH[0] / 2, r["L0.z"] + math.cos(phi) * LENGTH[0] / 2)
    head = top[1]
    cx = cz = 0.0
    for k in range(4):
        if k > 0:
            phi += r[f"J{k}.q"]
        bottom = (top[0] - LENGTH[k] * math.sin(phi), top[1] - LENGTH[k] * math.cos(phi))
        cx += MASS[k] * (top[0] + bottom[0]) / 2
        cz += MASS[k] * (top[1] + bottom[1]) / 2
        top = bottom
    m = sum(MASS)
    return cx / m, cz / m, head - top[1]


def judge(table):
    rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(table))]
    touch = [[r[f"contact(L{k})"] > 0 for k in range(4)] for r in rows]
    joints_fine = all(
        lo - 0.3 <= r[f"J{j + 1}.q"] <= hi + 0.3 for r in rows for j, (lo, hi) in enumerate(RANGE)
    )
    first = next((i for i, c in enumerate(touch) if any(c)), None)
    hops = []  # (take-off, duration, rise, R33, span, foot alone, clean)
    if first is not None:
        stance_from, i = first, first
        while i < len(rows):
            if any(touch[i]):
                i += 1
                continue
            start = i
            while i < len(rows) and not any(touch[i]):
                i += 1
            if i == len(rows):
                break  # still in the air at the end: not counted
            others = any(any(c[:3]) for c in touch[stance_from:start])
            duration = rows[i]["t"] - rows[start]["t"]
            z0 = forward(rows[start])[1]
            apex = max(rows[start:i], key=lambda r: forward(r)[1])
            _, za, span = forward(apex)
            rise, r33 = za - z0, apex["L0.R33"]
            clean = joints_fine and duration >= 0.3 and rise >= 0.1 and r33 >= 0.9 and span >= 1.5
            hops.append((rows[start]["t"], duration, rise, r33, span, not others, clean))
            stance_from = i
    best = streak = 0
    for h in hops:
        streak = streak + 1 if h[5] and h[6] else 0
        best = max(best, streak)
    com_x = forward(rows[-1])[0] - forward(rows[0])[0]
    last = rows[-1]
    others = [f"L{k}" for k in range(3) if last[f"contact(L{k})"] > 0]
    if others:
        end = "+".join(others) + " touching"
    elif last["L0.R33"] < 0.81:
        end = f"tipped (L0.R33 {last['L0.R33']:.2f})"
    else:
        end = "time limit"
    return best, hops, last["t"], com_x, joints_fine, end


def simulate(egc, graph, params, table):
    cmd = [egc, "simulate", graph, "--out", table]
    if params:
        cmd[3:3] = ["--params", params]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def best_candidate(evals_csv, header):
    best = None
    for row in csv.reader(open(evals_csv)):
        fitness = float(row[2])
        if fitness == fitness and (best is None or fitness > best[0]):
            best = (fitness, row)
    fitness, row = best
    return fitness, dict(zip(header[3:], map(float, row[3:])))


def line(name, best, hops, t, dx, fine, end):
    n_clean = sum(1 for h in hops if h[5] and h[6])
    longest = max((h[1] for h in hops), default=0.0)
    rise = max((h[2] for h in hops), default=0.0)
    return (
        f"{name}: lasted {t:6.3f} s ({end})  flights {len(hops):2d} (longest {longest:.3f} s, "
        f"best rise {rise:.3f} m)  clean on the foot alone {n_clean:2d}  in a row {best:2d}  "
        f"forward {dx:6.2f} m  joints {'fine' if fine else 'PAST'}  "
        f"{'success' if best >= HOPS else 'miss'}"
    )


def main():
    egc, target = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as tmp:
        table = os.path.join(tmp, "t.csv")
        if os.path.isfile(target):
            simulate(egc, target, sys.argv[3] if len(sys.argv) > 3 else None, table)
            best, hops, t, dx, fine, end = judge(table)
            for h in hops:
                print(
                    f"  take-off {h[0]:6.3f} s  flight {h[1]:.3f} s  rise {h[2]:.3f} m  "
                    f"R33 {h[3]:.3f}  span {h[4]:.2f} m  foot alone {'yes' if h[5] else 'no '}  "
                    f"{'clean' if h[6] else '-'}"
                )
            print(line(os.path.basename(target), best, hops, t, dx, fine, end))
            return
        graph = os.path.join(target, "input.egraph")
        with open(os.path.join(target, "evaluations.csv")) as f:
            header = next(csv.reader(f))
        runs = sorted(f for f in os.listdir(os.path.join(target, "runs")) if f.endswith(".evals.csv"))
        ok = 0
        for name in runs:
            fitness, params = best_candidate(os.path.join(target, "runs", name), header)
            p = os.path.join(tmp, "p.json")
            json.dump({"version": 1, "objective": fitness, "params": params}, open(p, "w"))
            simulate(egc, graph, p, table)
            best, hops, t, dx, fine, end = judge(table)
            ok += best >= HOPS
            print(f"objective {fitness:8.4f}  " + line(name.split(".")[0], best, hops, t, dx, fine, end))
        print(f"{ok} of {len(runs)} runs: at least {HOPS} clean hops in a row on the foot alone")


if __name__ == "__main__":
    main()
