#!/usr/bin/env bash
# Table VI over seeds: flies every kept network of a recipe's four algorithms (default the shipped DQfD recipe)
# (each run's network chosen by its best 300-mission validation, as the shipped Table VI rows
# are) on MISSIONS missions at J in [2, 10], T_t 100 s, on SEED (default 2, the test seed), and
# prints one Markdown row per network and one per algorithm: the mean over its seeds and the
# range. Beside each: its run's validation SR averaged over the second half of training
# (episodes 5 000-10 000, 300 validation missions every 500: eleven networks of the run, so
# less sensitive to which one the rule picked). Last, Table VI's two orderings (D3QN − Dueling DQN,
# DDQN − DQN) paired by seed: the mean SR difference with a 95 % t interval over the seeds.
# A network whose file is missing is listed as such.
# Usage: scripts/table-vi-seeds.sh [OUT]   (OUT defaults to standard output)
#        RECIPE=s1-long scripts/table-vi-seeds.sh   (the paper's recipe at its 10 000 episodes: the
#          seeds scripts/paper-recipe-seeds.sh lists)
#        RULE=B RECIPE=s1-long scripts/table-vi-seeds.sh   (each run's network chosen by rule B,
#          scripts/select-network.sh, instead: only the runs that kept every network; the others missing)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-/dev/stdout}"
BIN=target/release/trainer-cli
MISSIONS="${MISSIONS:-5000}"
SEED="${SEED:-2}"
[ -x "$BIN" ] || cargo build --release --workspace --all-targets --locked
# RECIPE: the runs' name without the algorithm (default the shipped DQfD recipe; `s1-long` for
# the paper's seven's recipe at the paper's 10 000 episodes).
recipe="${RECIPE:-s1-guarded-dqfd-decay-long}"
# ALGORITHM SEED RUN: each network is the app's (static/policies/RUN.json) or, for a run
# not in the app's lineup, the one kept in docs/training/RUN/policy.json. The seeds each recipe has: the DQfD
# recipe D3QN's 1, 2 and 4 (3's network did not survive) and the others' 1 and 2; the paper's
# recipe at 10 000 episodes those of scripts/paper-recipe-seeds.sh (SEEDS: one list per
# algorithm, in ALGORITHMS' order).
ALGORITHMS=(D3QN:d3qn Dueling_DQN:dueling DDQN:ddqn DQN:dqn)
case "$recipe" in
  s1-guarded-dqfd-decay-long) SEEDS=("1 2 4" "1 2" "1 2" "1 2") ;;
  s1-long)
    source scripts/paper-recipe-seeds.sh
    SEEDS=("$PAPER_SEEDS_D3QN_DUELING" "$PAPER_SEEDS_D3QN_DUELING" "$PAPER_SEEDS_DDQN_DQN" "$PAPER_SEEDS_DDQN_DQN") ;;
  *) SEEDS=("1 2" "1 2" "1 2" "1 2") ;;
esac
NETWORKS=$(for k in "${!ALGORITHMS[@]}"; do
  IFS=: read -r algo prefix <<< "${ALGORITHMS[$k]}"
  for seed in ${SEEDS[$k]}; do
    suffix=""
    [ "$seed" = 1 ] || suffix="-seed$seed"
    echo "$algo $seed $prefix-$recipe$suffix"
  done
done)
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
while read -r algo seed run; do
  [ -n "$algo" ] || continue
  if [ "${RULE:-A}" = B ]; then
    file="docs/training/$run/policy-selected.json"
  else
    file="static/policies/$run.json"
    [ -f "$file" ] || file="docs/training/$run/policy.json"
  fi
  if [ -f "$file" ]; then
    report=$("$BIN" eval --policy d3qn --weights "$file" --random "$MISSIONS" --seed "$SEED" --json | tr -d "\n")
    echo "$algo $seed $file $report" >> "$tmp"
  else
    echo "$algo $seed $file missing" >> "$tmp"
  fi
done <<< "$NETWORKS"
python3 - "$tmp" "$MISSIONS" "$SEED" > "$out" <<'PY'
import csv, json, os, statistics, sys
path, missions, seed = sys.argv[1], sys.argv[2], sys.argv[3]


def curve_sr(file):
    """Mean validation SR (%) over episodes 5 000-10 000 of the network's run, or None."""
    name = os.path.basename(os.path.dirname(file)) if file.startswith("docs/training/") else os.path.basename(file)[:-5]
    log = f"docs/training/{name}/eval.csv"
    if not os.path.exists(log):
        return None
    srs = [float(r["sr"]) for r in csv.DictReader(open(log)) if 5000 <= int(r["episode"]) <= 10000]
    return 100 * statistics.mean(srs) if srs else None

# The paper's Table VI (S1, T_t 100 s): SR, DR, CR in %, as `trainer-cli tables` wrote them
# beside its rows of the paper's recipe (trainer-cli/src/report/paper.rs).
paper = {r["row"]: (r["paper_sr_pct"], r["paper_dr_pct"], r["paper_cr_pct"])
         for r in csv.DictReader(open("docs/results/algorithms.csv"))
         if r["row"] in ("D3QN", "Dueling DQN", "DDQN", "DQN")}
rows, by_algo, sr_by_seed = [], {}, {}
for line in open(path):
    algo, seed_, file, rest = line.rstrip("\n").split(" ", 3)
    algo = algo.replace("_", " ")
    if rest == "missing":
        rows.append(f"| {algo} | {seed_} | `{file}` missing | | | | | |")
        continue
    r = json.loads(rest)
    sr, dr, cr, dsr = (100 * r[k] for k in ("sr", "dr", "cr", "dsr"))
    lo, hi = (100 * x for x in r["sr_ci95"])
    c = curve_sr(file)
    rows.append(f"| {algo} | {seed_} | {sr:.2f} [{lo:.2f}, {hi:.2f}] | {dr:.2f} | {cr:.2f} | {dsr:.2f} | "
                + ("" if c is None else f"{c:.2f}") + f" | `{file}` |")
    by_algo.setdefault(algo, []).append((sr, dr, cr, dsr, c))
    sr_by_seed.setdefault(algo, {})[int(seed_)] = sr
print(f"Seed {seed}, {missions} missions a network, J in [2, 10], T_t 100 s; SR [95 % CI], DR, CR, DSR in %.\n")
print("| algorithm | seed | SR | DR | CR | DSR | validation SR, episodes 5 000-10 000 | network |")
print("|---|---|---|---|---|---|---|---|")
print("\n".join(rows))
print("\nOver seeds (mean; range; the paper's SR / DR / CR):\n")
print("| algorithm | seeds | SR | DR | CR | DSR | validation SR, episodes 5 000-10 000 | paper |")
print("|---|---|---|---|---|---|---|---|")
for algo in paper:
    v = by_algo.get(algo, [])
    if not v:
        continue
    cols = []
    for k in range(5):
        xs = [x[k] for x in v if x[k] is not None]
        cols.append(f"{statistics.mean(xs):.2f} ({min(xs):.2f}-{max(xs):.2f})" if xs else "")
    p = paper[algo]
    print(f"| {algo} | {len(v)} | " + " | ".join(cols) + f" | {p[0]} / {p[1]} / {p[2]} |")

# Table VI's two orderings, paired by seed (the same seed's missions and training draws): the
# mean SR difference over the seeds both algorithms have, with a 95 % Student t interval over
# seeds (the run-to-run spread; each network's own 5 000-mission interval is narrower).
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
        2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
        2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def t975(df):
    """The 97.5 % quantile of Student's t with df degrees of freedom: tabled to 30, then the
    Cornish-Fisher expansion about the normal's 1.960 (within 0.001 past 30)."""
    if df <= len(T975):
        return T975[df - 1]
    z = 1.959964
    return z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)


pairs = [(a, b) for a, b in (("D3QN", "Dueling DQN"), ("DDQN", "DQN")) if a in sr_by_seed and b in sr_by_seed]
if pairs:
    print("\nThe orderings, paired by seed (SR difference in points; the paper's difference beside it):\n")
    print("| ordering | seeds | per seed | mean [95 % t interval over seeds] | paper |")
    print("|---|---|---|---|---|")
for a, b in pairs:
    seeds = sorted(set(sr_by_seed[a]) & set(sr_by_seed[b]))
    d = [sr_by_seed[a][k] - sr_by_seed[b][k] for k in seeds]
    if not d:
        continue
    m = statistics.mean(d)
    ci = ""
    if len(d) > 1:
        h = t975(len(d) - 1) * statistics.stdev(d) / len(d) ** 0.5
        ci = f" [{m - h:+.2f}, {m + h:+.2f}]"
    per = ", ".join(f"{k}: {x:+.2f}" for k, x in zip(seeds, d))
    pd = float(paper[a][0]) - float(paper[b][0])
    print(f"| {a} − {b} | {len(d)} | {per} | {m:+.2f}{ci} | {pd:+.1f} |")
PY
