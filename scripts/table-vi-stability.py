#!/usr/bin/env python3
"""Table VI's stability claim, measured: the paper (Sec. VI-E) saw the training reward of Dueling
DQN, DDQN and DQN "drop after a certain number of episodes, while D3QN does not". For every kept
run of a recipe's four algorithms (docs/training/RUN/metrics.csv and eval.csv) this prints:

- the largest drop of the training reward's trailing 500-episode mean, from its highest value so
  far to any later value (episodes 1 000 to the end; reward units), and where the peak was;
- the drop from that curve's peak to its last value (the run's end);
- the same two for the validation SR curve (300 missions every 500 episodes; points of SR; its
  noise alone is about 2-3 points a reading, so drops of that size mean nothing);

one row per run and one per algorithm (mean over its seeds, and the range). The measures were
fixed before the runs' curves were read this way (2026-12-22).

Usage: scripts/table-vi-stability.py [RECIPE]   (default s1-long: the paper's recipe at 10 000
episodes; s1-guarded-dqfd-decay-long: the shipped DQfD recipe)
"""

import csv
import json
import os
import statistics
import subprocess
import sys

ALGORITHMS = [("D3QN", "d3qn"), ("Dueling DQN", "dueling"), ("DDQN", "ddqn"), ("DQN", "dqn")]
WINDOW = 500
FROM_EPISODE = 1000


def listed_seeds(prefix):
    """The seeds sweeps/table-vi.toml gives `prefix` at the paper's recipe (as `trainer-cli sweep
    tasks` expands it)."""
    tasks = json.loads(subprocess.run(
        ["target/release/trainer-cli", "sweep", "tasks", "sweeps/table-vi.toml", "--json"],
        capture_output=True, text=True, check=True,
    ).stdout)
    seeds = [int(t["vars"]["seed"]) for t in tasks if t["vars"]["algo"] == prefix]
    if not seeds:
        sys.exit(f"sweeps/table-vi.toml lists no seeds of {prefix}")
    return seeds


def runs_of(prefix, recipe):
    """(seed, run directory) for every kept run of `prefix-recipe`: at the paper's recipe
    (`s1-long`) the seeds sweeps/table-vi.toml lists (a listed run not kept is named on
    standard error), for another recipe every kept seed of 1-99."""
    seeds = listed_seeds(prefix) if recipe == "s1-long" else range(1, 100)
    out = []
    for seed in seeds:
        name = f"{prefix}-{recipe}" + ("" if seed == 1 else f"-seed{seed}")
        d = os.path.join("docs/training", name)
        if os.path.exists(os.path.join(d, "metrics.csv")):
            out.append((seed, d))
        elif recipe == "s1-long":
            print(f"{name}: listed in sweeps/table-vi.toml, not kept in {d}", file=sys.stderr)
    return out


def drawdown(points):
    """(largest peak-to-later-value drop, that peak's value, its episode, highest value minus
    last value)."""
    worst = (0.0, points[0][1], points[0][0])
    peak, peak_at = float("-inf"), None
    for episode, value in points:
        if value > peak:
            peak, peak_at = value, episode
        if peak - value > worst[0]:
            worst = (peak - value, peak, peak_at)
    return worst[0], worst[1], worst[2], peak - points[-1][1]


def reward_curve(d):
    rewards = [float(r["reward"]) for r in csv.DictReader(open(os.path.join(d, "metrics.csv")))]
    out, total = [], 0.0
    for i, x in enumerate(rewards):
        total += x
        if i >= WINDOW:
            total -= rewards[i - WINDOW]
        if i + 1 >= max(WINDOW, FROM_EPISODE):
            out.append((i + 1, total / WINDOW))
    return out


def sr_curve(d):
    rows = csv.DictReader(open(os.path.join(d, "eval.csv")))
    return [(int(r["episode"]), 100 * float(r["sr"])) for r in rows if int(r["episode"]) >= FROM_EPISODE]


def main():
    recipe = sys.argv[1] if len(sys.argv) > 1 else "s1-long"
    print(f"Recipe `{recipe}`: training reward = trailing {WINDOW}-episode mean from episode "
          f"{FROM_EPISODE}; validation SR in points.\n")
    print("| algorithm | seed | reward: largest drop, from (episode) | reward: highest − end | "
          "validation SR: largest drop, from (episode) | validation SR: highest − end |")
    print("|---|---|---|---|---|---|")
    summary = []
    for label, prefix in ALGORITHMS:
        rows = []
        for seed, d in runs_of(prefix, recipe):
            r_drop, r_peak, r_at, r_end = drawdown(reward_curve(d))
            s_drop, s_peak, s_at, s_end = drawdown(sr_curve(d))
            rows.append((r_drop, r_end, s_drop, s_end))
            print(f"| {label} | {seed} | {r_drop:.1f} from {r_peak:.1f} ({r_at}) | {r_end:.1f} | "
                  f"{s_drop:.1f} from {s_peak:.1f} ({s_at}) | {s_end:.1f} |")
        summary.append((label, rows))
    print("\nOver seeds (mean; range):\n")
    print("| algorithm | seeds | reward: largest drop | reward: highest − end | validation SR: largest drop | validation SR: highest − end |")
    print("|---|---|---|---|---|---|")
    for label, rows in summary:
        if not rows:
            print(f"| {label} | 0 | | | | |")
            continue
        cells = []
        for k in range(4):
            xs = [r[k] for r in rows]
            cells.append(f"{statistics.mean(xs):.1f} ({min(xs):.1f}-{max(xs):.1f})")
        print(f"| {label} | {len(rows)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
