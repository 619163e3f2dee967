#!/usr/bin/env python3
"""Smoothness of flown trajectories (JSON lines from `trainer-cli simulate --batch`): the mean
heading change per step in degrees, and the share of steps that turn by more than 20 degrees
(the waypoint baseline's alternation and the early learned policies' 20-60 degree swings are
what SPEC.md's calibration section calls unsmooth). Steps at speed 0 are left out (a hovering
UAV's heading is not a path).

Usage: scripts/smoothness.py TRAJECTORIES.jsonl [...]"""
import json
import math
import sys


def turns(traj):
    steps = traj["steps"]
    for a, b in zip(steps, steps[1:]):
        vx, vy = b["velocity"]
        if math.hypot(vx, vy) < 1e-9:
            continue
        d = (b["heading"] - a["heading"] + math.pi) % (2 * math.pi) - math.pi
        yield abs(math.degrees(d))


def main(paths):
    for path in paths:
        all_turns = []
        with open(path) as f:
            for line in f:
                if line.strip():
                    all_turns.extend(turns(json.loads(line)))
        n = len(all_turns)
        if n == 0:
            print(f"{path}: no moving steps")
            continue
        mean = sum(all_turns) / n
        sharp = sum(t > 20.0 + 1e-9 for t in all_turns) / n
        print(f"{path}: {n} moving steps, mean heading change {mean:.1f} deg, "
              f"{100 * sharp:.1f} % of steps turn more than 20 deg")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
