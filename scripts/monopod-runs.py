#!/usr/bin/env python3
"""Judges every run of a `egc learn` experiment on examples/robots/monopod_forward.egraph
from `egc simulate --out` alone, independently of egc's own motion report.

For each run it takes the run's best candidate from `runs/run-NN.evals.csv`, runs it
with `egc simulate FILE --params P --out CSV`, and reads the table: the centre of mass'
forward travel (from each link's centre and the masses in monopod.urdf's text, not the
simulator's `com.*`), the time the run lasted (8 s, or earlier where the stop rule
ended it), whether any link but the foot touched the floor, and the landings.
A run succeeds with at least 3 m forward and the foot alone on the floor.

    scripts/monopod-runs.py EGC EXPERIMENT_DIR

EGC is the egc binary (e.g. target/release/egc).
"""
import csv
import json
import os
import re
import subprocess
import sys
import tempfile

LINKS = ["body", "thigh", "shank", "foot"]


def masses(urdf):
    """Each link's `<mass value=...>`, read from the URDF's text."""
    out, link = {}, None
    for line in open(urdf):
        if m := re.search(r'<link name="([^"]+)"', line):
            link = m.group(1)
        if (m := re.search(r'<mass value="([^"]+)"', line)) and link:
            out[link] = float(m.group(1))
    return out


def best_candidate(evals_csv, header):
    with open(evals_csv) as f:
        reader = csv.reader(f)
        best = None
        for row in reader:
            fitness = float(row[2])
            if fitness == fitness and (best is None or fitness > best[0]):
                best = (fitness, row)
    fitness, row = best
    return fitness, dict(zip(header[3:], map(float, row[3:])))


def judge(table, mass):
    rows = list(csv.DictReader(open(table)))
    total = sum(mass[l] for l in LINKS)
    com_x = lambda r: sum(mass[l] * float(r[f"{l}.x"]) for l in LINKS) / total
    other = sum(
        1 for r in rows if any(float(r[f"contact({l})"]) > 0 for l in LINKS[:3])
    )
    landings = sum(
        1
        for a, b in zip(rows, rows[1:])
        if float(a["contact(foot)"]) == 0 and float(b["contact(foot)"]) > 0
    )
    return float(rows[-1]["t"]), com_x(rows[-1]) - com_x(rows[0]), other, landings


def main():
    egc, exp = sys.argv[1], sys.argv[2]
    source = os.path.join(exp, "input.egraph")
    mass = masses(os.path.join(os.path.dirname(__file__), "..", "examples", "robots", "monopod.urdf"))
    runs = sorted(f for f in os.listdir(os.path.join(exp, "runs")) if f.endswith(".evals.csv"))
    # The runs' logs have no header; the merged log's names the columns.
    with open(os.path.join(exp, "evaluations.csv")) as f:
        header = next(csv.reader(f))
    ok = 0
    with tempfile.TemporaryDirectory() as tmp:
        # The experiment's copy of the input names its robot relative to the example.
        graph = os.path.join(tmp, "input.egraph")
        text = open(source).read().replace(
            'from "monopod.urdf"',
            'from "%s"' % os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "examples", "robots", "monopod.urdf")),
        )
        open(graph, "w").write(text)
        for name in runs:
            fitness, params = best_candidate(os.path.join(exp, "runs", name), header)
            p = os.path.join(tmp, "p.json")
            json.dump({"version": 1, "objective": fitness, "params": params}, open(p, "w"))
            table = os.path.join(tmp, "t.csv")
            subprocess.run(
                [egc, "simulate", graph, "--params", p, "--out", table],
                check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            )
            t, dx, other, landings = judge(table, mass)
            good = dx >= 3.0 and other == 0
            ok += good
            print(
                f"{name.split('.')[0]}: objective {fitness:8.4f}  lasted {t:.3f} s  "
                f"forward {dx:6.3f} m  landings {landings:3d}  "
                f"other links on the floor: {'no' if other == 0 else 'yes'}  "
                f"{'success' if good else 'miss'}"
            )
    print(f"{ok} of {len(runs)} runs: at least 3 m forward on the foot alone")


if __name__ == "__main__":
    main()
