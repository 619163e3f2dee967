#!/usr/bin/env bash
# Copies each finished run's best policy (best greedy validation SR, policy-best.json) to where
# it is kept: static/policies/NAME.json for the app's lineup (the ids of
# static/policies/index.json, a hand-curated manifest with labels, groups and descriptions),
# docs/training/NAME/policy.json for every other policy the tables fly; and puts the run's
# metrics, validation log, config and training curves under docs/training/NAME/.
# Usage: scripts/ship-policies.sh TRAIN_COMMIT [NAME...]   (the commit whose trainer produced the
#   runs; with NAMEs only those are shipped again, the others and their sections stay as they are)
#   RUNS=runs/sweeps/training/runs scripts/ship-policies.sh ...   ships runs a sweep trained
#   SHIP_FROM='d3qn-s3=d3qn-s3-c' scripts/ship-policies.sh ...   ships runs/d3qn-s3-c as d3qn-s3
#   SHIP_FINAL='NAME ...' scripts/ship-policies.sh ...   ships those runs' final network (policy.json)
#     instead of policy-best.json, where 2 000 validation missions preferred it (300 are noisy)
#   Runs in SELECTED (below) also keep the network selection rule B chose
#     (scripts/select-network.sh: runs/NAME/policy-selected.json) in
#     docs/training/NAME/policy-selected.json, with its selection.csv.
# The ensembles (ENSEMBLE below) are built last from their members' files with `trainer-cli
# ensemble`; a member that is not shipped on its own keeps its network (chosen as above) in
# docs/training/NAME/policy.json (KEEP_NETWORK), so a machine without runs/ can rebuild them.
set -euo pipefail
cd "$(dirname "$0")/.."
commit="${1:?usage: scripts/ship-policies.sh TRAIN_COMMIT [NAME...]}"
shift
ONLY="$*"
# Where the training runs are: runs/ (a run trained by `trainer-cli train`), or a sweep's
# runs folder, e.g. RUNS=runs/sweeps/training/runs for runs of sweeps/training.toml.
RUNS="${RUNS:-runs}"
export RUNS
BIN=target/release/trainer-cli
# The whole workspace (`-p trainer-cli` alone resolves other features and rebuilds burn).
[ -x "$BIN" ] || cargo build --release --workspace --all-targets --locked
mkdir -p static/policies
# The app's lineup: the manifest's ids (its first entry is the app's default).
LINEUP=$(python3 -c 'import json; print(" ".join(e["id"] for e in json.load(open("static/policies/index.json"))["policies"]))')
# Where a shipped policy's file lives.
policy_path() {
  case " $LINEUP " in *" $1 "*) echo "static/policies/$1.json" ;; *) echo "docs/training/$1/policy.json" ;; esac
}
SHIPPED="d3qn-s1-distilled d3qn-s1-guarded-dqfd-ensemble d3qn-noca-s1-distilled d3qn-s1 d3qn-s1-long dueling-s1-long ddqn-s1-long dqn-s1-long d3qn-s1-flagged-long d3qn-s1-guarded-long d3qn-s1-guarded-dqfd-decay-long-seed2 d3qn-s2 d3qn-s3 dueling-s1 ddqn-s1 dqn-s1 d3qn-noca-s1 d3qn-s1-masked d3qn-s1-guarded-dqfd-decay-long dueling-s1-guarded-dqfd-decay-long ddqn-s1-guarded-dqfd-decay-long dqn-s1-guarded-dqfd-decay-long d3qn-s3-guarded-dqfd-decay-long d3qn-s3-guarded-dqfd-a3-100-long d3qn-s3-distilled d3qn-s3-ensemble-taught d3qn-noca-s1-guarded-dqfd-decay-long"
# The paper's recipe at 10 000 episodes, seeds 2 and up of Table VI's four algorithms: documented,
# not shipped; each keeps its network for `trainer-cli sweep gather --kept` and rule B's choice as
# well (their trainer kept every validated network; seeds 2 and 3 of all four were trained again
# by such a trainer, repeating their eval.csv to the digit). sweeps/table-vi.toml lists them.
PAPER_RECIPE_SEEDS=$("$BIN" sweep tasks sweeps/table-vi.toml | grep -- -seed | tr "\n" " ")
DOCS_ONLY="$PAPER_RECIPE_SEEDS d3qn-s1-teacher d3qn-s1-teacher-seed2 d3qn-s1-teacher-seed4 dueling-s1-guarded-dqfd-decay-long-seed2 ddqn-s1-guarded-dqfd-decay-long-seed2 dqn-s1-guarded-dqfd-decay-long-seed2 d3qn-s1-distilled-seed13 d3qn-s1-distilled-all-seed12 d3qn-s1-distilled-all-seed13 d3qn-s3-ensemble-taught-noise5-gap30-seed11 d3qn-s3-ensemble-taught-noise5-gap30-all-seed11 d3qn-s3-ensemble-taught-noise5-gap30-all-seed13 d3qn-s3-ensemble-taught-noise5-gap30-margin3-seed12 d3qn-s3-ensemble-taught-noise5-gap30-margin4-seed12 d3qn-s3-ensemble-taught-noise5-seed12 d3qn-s3-ensemble-taught-noise10-seed12 d3qn-s3-ensemble-taught-noise5-gap30-seed12 d3qn-s3-ensemble-taught-noise5-gap30-seed13 d3qn-s3-ensemble-taught-noise5-gap30-dense-seed12 d3qn-s3-ensemble-taught-noise5-gap100-seed12 d3qn-s3-ensemble-taught-seed12 d3qn-s3-ensemble-taught-seed11 d3qn-s3-ensemble-taught-seed13 d3qn-s3-ensemble-taught-rw3-seed12 d3qn-s3-ensemble-taught-rw6-seed12 d3qn-s3-ensemble-taught-gap30-seed12 d3qn-s3-ensemble-taught-m4-seed13 d3qn-s3-distilled-seed11 d3qn-s3-distilled-seed12 d3qn-s3-guarded-dqfd-a3-100-fixed-long d3qn-s1-distilled-seed11 d3qn-s1-distilled-seed12 d3qn-noca-s1-distilled-plain-teacher d3qn-s1-distilled-plain-teacher d3qn-s1-distilled-no-ranking d3qn-s1-distilled-no-ranking-j20 d3qn-s1-guarded-dqfd-decay-long-seed4 d3qn-s1-guarded-dqfd d3qn-s1-guarded-dqfd-long d3qn-s1-guarded-dqfd-a4-2 d3qn-s1-guarded-dqfd-a4-2-long d3qn-s1-guarded-dqfd-turn-long d3qn-s1-guarded-dqfd-decay-long-seed3 d3qn-s1-guarded-dqfd-decay-14k d3qn-s1-guarded-dqfd-decay-14k-seed2 d3qn-s1-guarded-long-seed2 d3qn-s1-guarded-long-seed3 d3qn-s1-seed2 d3qn-s1-seed3 d3qn-s1-masked-seed2 d3qn-s1-masked-seed3"
# Documented runs whose network an ensemble uses (kept in docs/training/NAME/policy.json).
# d3qn-s1-guarded-dqfd-decay-long's (its 9 000-episode best validation; runs/ did not survive) is
# shipped again as Table VI's D3QN at the shipped recipe: `git show 20c6f67:static/policies/d3qn-s1-guarded-dqfd-decay-long.json`,
# the same network as docs/training/d3qn-s1-guarded-dqfd-decay-long/policy.json (the ensemble's member).
# Table VI's other seeds of the shipped recipe and of the paper's recipe at 10 000 episodes keep
# theirs for `trainer-cli sweep gather --kept` (sweeps/table-vi.toml, sweeps/table-vi-dqfd.toml).
KEEP_NETWORK="$PAPER_RECIPE_SEEDS d3qn-s1-teacher d3qn-s1-teacher-seed2 d3qn-s1-teacher-seed4 d3qn-s1-guarded-dqfd-decay-long-seed4 dueling-s1-guarded-dqfd-decay-long-seed2 ddqn-s1-guarded-dqfd-decay-long-seed2 dqn-s1-guarded-dqfd-decay-long-seed2"
# Where the network a run keeps was chosen by a recipe, not by its own validation.
TEACHER_WHY="the network the teacher's ensemble stage takes (recipes/d3qn-s1-distilled.toml)"
declare -A WHY=(
  [d3qn-s1-teacher]="$TEACHER_WHY: the best greedy validation SR (300 episodes, validation seed; never the test seed 2)"
  [d3qn-s1-teacher-seed2]="$TEACHER_WHY: the run's final network"
  [d3qn-s1-teacher-seed4]="$TEACHER_WHY: the run's final network"
)
# Runs chosen by rule B as well.
SELECTED="$PAPER_RECIPE_SEEDS"
# Ensembles (beyond the paper): the mean Q of their members (trainer-cli ensemble), in this order.
declare -A ENSEMBLE=(
  [d3qn-s1-guarded-dqfd-ensemble]="docs/training/d3qn-s1-teacher/policy.json docs/training/d3qn-s1-teacher-seed2/policy.json docs/training/d3qn-s1-teacher-seed4/policy.json"
)
# Distilled students (beyond the paper): NAME -> "RUN_DIR ROUND RECIPE SEEDS", the round whose
# network 5 000 validation missions chose (best SR at J 2-10 among rounds 4-9, as
# scripts/validate-rounds.sh prints them; never the test seed). The lineup's three students are
# distilled from the teacher as its recipe makes it at HEAD (docs/training/d3qn-s1-teacher*,
# runs/reship/ on the machine that made them) and shipped by their recipe
# (`trainer-cli recipe recipes/NAME.toml --runs $RECIPE_RUNS`, default runs/reship), which
# names the chosen seed's distillation and round:
# - d3qn-s1-distilled: seed 11's round 4, 99.58 % (seed 12's round 8 99.44, seed 13's round 9 99.36);
# - d3qn-s3-ensemble-taught: seed 12's round 8, 99.90 % (seed 11's round 9 99.88, seed 13's
#   round 9 99.86); how its flags were chosen among the variants below: docs/training/README.md;
# - d3qn-noca-s1-distilled: its one seed's round 7, 90.92 %.
# The other entries are earlier recipes and variants, distilled from the teachers of their time
# (documented only: their distil.csv; d3qn-s3-distilled's file is kept for the tables).
declare -A DISTILLED=(
  [d3qn-s1-distilled]="runs/reship/d3qn-s1-distilled-all-seed11 4 d3qn-s1-distilled-all-seed11"
  [d3qn-s1-distilled-all-seed12]="runs/reship/d3qn-s1-distilled-all-seed12 8"
  [d3qn-s1-distilled-all-seed13]="runs/reship/d3qn-s1-distilled-all-seed13 9"
  [d3qn-s1-distilled-seed13]="runs/d3qn-s1-distilled-seed13 4"
  [d3qn-s1-distilled-seed11]="runs/distil-d 4"
  [d3qn-s1-distilled-seed12]="runs/d3qn-s1-distilled-seed12 6"
  [d3qn-noca-s1-distilled]="runs/reship/d3qn-noca-s1-distilled 7"
  [d3qn-noca-s1-distilled-plain-teacher]="runs/d3qn-noca-s1-distilled-plain-teacher 8"
  [d3qn-s1-distilled-plain-teacher]="runs/distil-c 6"
  [d3qn-s1-distilled-no-ranking]="runs/distil-a 8"
  [d3qn-s1-distilled-no-ranking-j20]="runs/distil-b 6"
  [d3qn-s3-distilled]="runs/d3qn-s3-distilled-seed13 6 d3qn-s3-distilled-seed13 two"
  [d3qn-s3-distilled-seed11]="runs/d3qn-s3-distilled-seed11 6"
  [d3qn-s3-distilled-seed12]="runs/d3qn-s3-distilled-seed12 7"
  [d3qn-s3-ensemble-taught]="runs/reship/d3qn-s3-ensemble-taught-noise5-gap30-all-seed12 8 d3qn-s3-ensemble-taught-noise5-gap30-all-seed12 three"
  [d3qn-s3-ensemble-taught-noise5-gap30-all-seed11]="runs/reship/d3qn-s3-ensemble-taught-noise5-gap30-all-seed11 9"
  [d3qn-s3-ensemble-taught-noise5-gap30-all-seed13]="runs/reship/d3qn-s3-ensemble-taught-noise5-gap30-all-seed13 9"
  [d3qn-s3-ensemble-taught-noise5-gap30-seed11]="runs/d3qn-s3-ensemble-taught-noise5-gap30-seed11 8"
  [d3qn-s3-ensemble-taught-noise5-gap30-margin3-seed12]="runs/d3qn-s3-ensemble-taught-noise5-gap30-margin3-seed12 8"
  [d3qn-s3-ensemble-taught-noise5-gap30-margin4-seed12]="runs/d3qn-s3-ensemble-taught-noise5-gap30-margin4-seed12 6"
  [d3qn-s3-ensemble-taught-noise5-seed12]="runs/d3qn-s3-ensemble-taught-noise5-seed12 8"
  [d3qn-s3-ensemble-taught-noise10-seed12]="runs/d3qn-s3-ensemble-taught-noise10-seed12 9"
  [d3qn-s3-ensemble-taught-noise5-gap30-seed12]="runs/d3qn-s3-ensemble-taught-noise5-gap30-seed12 7"
  [d3qn-s3-ensemble-taught-noise5-gap30-seed13]="runs/d3qn-s3-ensemble-taught-noise5-gap30-seed13 5"
  [d3qn-s3-ensemble-taught-noise5-gap30-dense-seed12]="runs/d3qn-s3-ensemble-taught-noise5-gap30-dense-seed12 6"
  [d3qn-s3-ensemble-taught-noise5-gap100-seed12]="runs/d3qn-s3-ensemble-taught-noise5-gap100-seed12 6"
  [d3qn-s3-ensemble-taught-seed12]="runs/d3qn-s3-ensemble-taught-seed12 8"
  [d3qn-s3-ensemble-taught-rw3-seed12]="runs/d3qn-s3-ensemble-taught-rw3-seed12 7"
  [d3qn-s3-ensemble-taught-rw6-seed12]="runs/d3qn-s3-ensemble-taught-rw6-seed12 5"
  [d3qn-s3-ensemble-taught-gap30-seed12]="runs/d3qn-s3-ensemble-taught-gap30-seed12 9"
  [d3qn-s3-ensemble-taught-seed11]="runs/d3qn-s3-ensemble-taught-seed11 8"
  [d3qn-s3-ensemble-taught-seed13]="runs/d3qn-s3-ensemble-taught-seed13 5"
  [d3qn-s3-ensemble-taught-m4-seed13]="runs/d3qn-s3-ensemble-taught-m4-seed13 9"
)
# Copies one of a run's networks (SRC: policy-best.json, policy.json or policy-selected.json) to
# DST with its provenance: the run, the trainer's commit, how the network was chosen and, for a
# resumed run, the recipe of NAME (the shipped name, not DST's file name: a kept network's file
# is docs/training/NAME/policy.json).
export_network() {
  python3 - "$1" "$2" "$3" "$commit" "$run" "${WHY[$3]:-}" <<'PY'
import json, sys
src, dst, name, commit, run, why = sys.argv[1:]
p = json.load(open(src))
p["meta"]["run"] = run
if p["meta"].get("commit", "unknown") == "unknown":
    p["meta"]["commit"] = commit
if src.endswith("policy-selected.json"):
    p["meta"]["selected"] = ("rule B (scripts/select-network.sh): the best SR on 2 000 validation missions among the run's "
                             "networks of its second half (validation seed; never the test seed 2)")
else:
    if src.endswith("policy-best.json"):
        p["meta"]["selected"] = "best greedy validation SR (300 episodes, validation seed; never the test seed 2)"
    else:
        p["meta"]["selected"] = "the run's final network: better than its best 300-episode validation on 2 000 validation missions (validation seed; never the test seed 2)"
if why:
    p["meta"]["selected"] = why
if "--resume" in p["meta"].get("command", ""):
    p["meta"]["recipe"] = f"sweeps/training.toml, task {name} (the command above resumed the run; its full config: docs/training/{name}/config.json)"
json.dump(p, open(dst, "w"), separators=(",", ":"))
PY
}
# A shipped policy whose best run had another name (the variant chosen by validation SR).
declare -A FROM=()
for pair in ${SHIP_FROM:-}; do FROM[${pair%%=*}]=${pair#*=}; done
for name in $SHIPPED $DOCS_ONLY; do
  if [ -n "$ONLY" ]; then case " $ONLY " in *" $name "*) ;; *) continue ;; esac; fi
  [ -n "${ENSEMBLE[$name]:-}" ] && continue # built from its members below
  if [ -n "${DISTILLED[$name]:-}" ]; then
    read -r run round recipe seeds <<< "${DISTILLED[$name]}"
    [ -f "$run/round-$round.json" ] || { echo "skip $name: no $run/round-$round.json"; continue; }
    mkdir -p "docs/training/$name"
    cp "$run/distil.csv" "docs/training/$name/"
    case " $SHIPPED " in *" $name "*)
      mkdir -p "$(dirname "$(policy_path "$name")")"
      if [ -f "recipes/$name.toml" ]; then
        # A lineup policy: its recipe ships it (every stage done in the runs folder).
        python3 - "recipes/$name.toml" "$run/round-$round.json" "${RECIPE_RUNS:-runs/reship}" <<'PY'
import sys, tomllib
recipe, want, runs = sys.argv[1:]
ship = tomllib.load(open(recipe, "rb"))["ship"].replace("{runs}", runs)
if ship != want:
    sys.exit(f"{recipe} ships {ship}, but DISTILLED in scripts/ship-policies.sh names {want}")
PY
        "$BIN" recipe "recipes/$name.toml" --runs "${RECIPE_RUNS:-runs/reship}" --out "$(policy_path "$name")"
        python3 - "$(policy_path "$name")" "$commit" <<'PY'
import json, sys
dst, commit = sys.argv[1:]
p = json.load(open(dst))
if p["meta"].get("commit", "unknown") == "unknown":
    p["meta"]["commit"] = commit
json.dump(p, open(dst, "w"), separators=(",", ":"))
PY
        echo "shipped $name (its recipe: round $round of $run)"
        continue
      fi
      python3 - "$run/round-$round.json" "$(policy_path "$name")" "$commit" "$run" "$name" "$round" "${recipe:-$name}" "${seeds:-three}" <<'PY'
import json, sys
src, dst, commit, run, name, round_, recipe, seeds = sys.argv[1:]
p = json.load(open(src))
p["name"] = name
p["meta"]["run"] = run
p["meta"]["round"] = round_
if p["meta"].get("commit", "unknown") == "unknown":
    p["meta"]["commit"] = commit
among = f"rounds 4-9 of the recipe's {seeds} seeds" if recipe != name and seeds != "one" else "its rounds 4-9"
p["meta"]["selected"] = f"round {round_} of {recipe}: the best SR at J 2-10 on 5 000 missions of the validation seed among {among} (never the test seed 2)"
p["meta"]["recipe"] = f"sweeps/distillation.toml, task {recipe}"
json.dump(p, open(dst, "w"), separators=(",", ":"))
PY
      echo "shipped $name (distilled, round $round of $run)" ;;
    esac
    continue
  fi
  run="$RUNS/${FROM[$name]:-$name}"
  [ -f "$run/policy-best.json" ] || { echo "skip $name: no $run/policy-best.json"; continue; }
  mkdir -p "docs/training/$name"
  cp "$run/metrics.csv" "$run/eval.csv" "$run/config.json" "docs/training/$name/"
  # The CPU of each start and resume (trainers from this stop on write it).
  if [ -f "$run/machine.log" ]; then cp "$run/machine.log" "docs/training/$name/"; fi
  "$BIN" plot "$run" --out "docs/training/$name/curves" > /dev/null && rm -f "docs/training/$name/curves.svg"
  dst=""
  case " $SHIPPED " in *" $name "*) dst=$(policy_path "$name") ;; esac
  case " $KEEP_NETWORK " in *" $name "*) dst="docs/training/$name/policy.json" ;; esac
  if [ -n "$dst" ]; then
    file=policy-best.json
    case " ${SHIP_FINAL:-} " in *" $name "*) file=policy.json ;; esac
    export_network "$run/$file" "$dst" "$name"
    echo "shipped $name to $dst"
  fi
  case " $SELECTED " in *" $name "*)
    [ -f "$run/policy-selected.json" ] || { echo "$name: no $run/policy-selected.json (run scripts/select-network.sh $name first)" >&2; exit 1; }
    cp "$run/selection.csv" "docs/training/$name/"
    export_network "$run/policy-selected.json" "docs/training/$name/policy-selected.json" "$name"
    echo "kept $name's rule-B network in docs/training/$name/policy-selected.json" ;;
  esac
done
for name in "${!ENSEMBLE[@]}"; do
  if [ -n "$ONLY" ]; then case " $ONLY " in *" $name "*) ;; *) continue ;; esac; fi
  # shellcheck disable=SC2086 # the member list splits into files
  mkdir -p "$(dirname "$(policy_path "$name")")"
  "$BIN" ensemble --name "$name" --out "$(policy_path "$name")" ${ENSEMBLE[$name]}
  python3 - "$(policy_path "$name")" "$commit" <<'PY'
import json, sys
dst, commit = sys.argv[1:]
p = json.load(open(dst))
if p["meta"].get("commit", "unknown") == "unknown":
    p["meta"]["commit"] = commit
p["meta"]["recipe"] = "scripts/ship-policies.sh (ENSEMBLE): trainer-cli ensemble of the files in `command`, described in member.K"
json.dump(p, open(dst, "w"), separators=(",", ":"))
PY
  echo "shipped $name (an ensemble)"
done
# Every entry of the app's manifest has its file.
for name in $LINEUP; do
  [ -f "static/policies/$name.json" ] || { echo "static/policies/index.json lists $name, but static/policies/$name.json is missing" >&2; exit 1; }
done
# The provenance of every policy: docs/training/policies.md.
# Each distilled policy's task in sweeps/distillation.toml (its flags there).
DISTIL_RUNS=$(for name in "${!DISTILLED[@]}"; do
  read -r _ _ recipe _ <<< "${DISTILLED[$name]}"
  echo "$name=${recipe:-$name}"
done | tr "\n" " ")
SHIP_COMMIT="$commit" ONLY="$ONLY" LINEUP="$LINEUP" SHIPPED="$SHIPPED" KEEP_NETWORK="$KEEP_NETWORK" DISTIL_RUNS="$DISTIL_RUNS" python3 - $SHIPPED $DOCS_ONLY <<'PY'
import csv, json, os, sys
out = ["# The trained policies", "",
       "Generated by `scripts/ship-policies.sh`. Validation: greedy, 300 episodes of the run's own validation seed",
       "(never the test seed 2); the shipped file is the validation with the best SR, or the run's final network",
       "where 2 000 validation missions preferred it (its `meta.selected` says which). Rates in %.", ""]
# A policy whose run is not on this machine (runs/ is not kept) keeps its section as it was.
old = {}
if os.path.exists("docs/training/policies.md"):
    current = None
    for line in open("docs/training/policies.md").read().split("\n"):
        if line.startswith("## "):
            current = line[3:].strip()
            old[current] = []
        if current:
            old[current].append(line)
runs = dict(pair.split("=", 1) for pair in os.environ.get("SHIP_FROM", "").split())
only = os.environ.get("ONLY", "").split()
lineup = os.environ["LINEUP"].split()
shipped_names = os.environ["SHIPPED"].split()
keep_network = os.environ.get("KEEP_NETWORK", "").split()
distil_runs = dict(pair.split("=", 1) for pair in os.environ.get("DISTIL_RUNS", "").split())
def kept(name):
    """Where a shipped policy's file is: the app's lineup in static/, the rest beside their run's files."""
    return f"static/policies/{name}.json" if name in lineup else f"docs/training/{name}/policy.json"
for name in sys.argv[1:]:
    if only and name not in only:
        out += old.get(name, [])
        continue
    if os.path.exists(f"docs/training/{name}/distil.csv"):
        shipped = name in shipped_names and os.path.exists(kept(name))
        recipe = (f"`trainer-cli recipe recipes/{name}.toml` (its distillation: `sweeps/distillation.toml, task {distil_runs.get(name, name)}`)"
                  if name in lineup else f"`sweeps/distillation.toml, task {distil_runs.get(name, name)}`")
        out += [f"## {name}", "", f"- recipe: {recipe} (`trainer-cli distil`, beyond the paper; docs/training/README.md)",
                f"- shipped: {kept(name) + ', ' + json.load(open(kept(name)))['meta']['selected'] if shipped else 'not shipped (documented here only)'}",
                f"- files: [distil.csv]({name}/distil.csv)", "",
                "Validation after each round: greedy, 500 missions of the trainer's validation seed, on the run's own missions.", "",
                "| round | flown by | observations | agreement | regret (random) | loss | SR | DR | CR | zone |", "|---|---|---|---|---|---|---|---|---|---|"]
        with open(f"docs/training/{name}/distil.csv") as f:
            for row in csv.DictReader(f):
                pct = lambda k: "" if row.get(k, "NaN") in ("NaN", "") else f"{100 * float(row[k]):.1f}"
                regret = "" if row.get("regret", "NaN") in ("NaN", "") else f"{float(row['regret']):.2f} ({float(row['random_regret']):.2f})"
                out.append(f"| {row['round']} | {row['driver']} | {row['total']} | {pct('agreement')} | {regret} | {float(row['loss']):.4f} | {pct('val_sr')} | {pct('val_dr')} | {pct('val_cr')} | {pct('val_zone')} |")
        out.append("")
        continue
    keep = f"docs/training/{name}/policy.json"
    if name in shipped_names and os.path.exists(kept(name)):
        src = kept(name)
    elif name in keep_network and os.path.exists(keep):
        src = keep
    else:
        src = f"{os.environ['RUNS']}/{runs.get(name, name)}/policy-best.json"
    if not os.path.exists(src) or not os.path.exists(f"docs/training/{name}/eval.csv"):
        out += old.get(name, [])
        continue
    meta = json.load(open(src))["meta"]
    out += [f"## {name}", "", f"- run: `{meta.get('run', 'runs/' + runs.get(name, name))}`", f"- command: `{meta['command']}`" + (f" (a resume; the recipe: `sweeps/training.toml, task {name}`, the full config below)" if "--resume" in meta["command"] else ""), f"- commit: {meta['commit'] if meta.get('commit', 'unknown') != 'unknown' else os.environ['SHIP_COMMIT']}",
            f"- shipped: {src if src == kept(name) else (src + ' (kept: ' + meta.get('selected', 'its network') + ')' if src == keep else 'not shipped (documented here only)')}, the network after {meta['episodes']} episodes ({meta['updates']} gradient steps)",
            f"- files: [metrics.csv]({name}/metrics.csv), [eval.csv]({name}/eval.csv), [config.json]({name}/config.json)", "",
            "| episode | SR | DR | CR | zone | timeout | mission time (s) |", "|---|---|---|---|---|---|---|"]
    with open(f"docs/training/{name}/eval.csv") as f:
        for row in csv.DictReader(f):
            if row["episode"] == "0":
                continue
            pct = lambda k: "" if row[k] == "NaN" else f"{100 * float(row[k]):.1f}"
            out.append(f"| {row['episode']} | {pct('sr')} | {pct('dr')} | {pct('cr')} | {pct('zone_rate')} | {pct('timeout_rate')} | {row['mission_time_s']} |")
    out += ["", f"![{name} training curves]({name}/curves.png)", ""]
open("docs/training/policies.md", "w").write("\n".join(out).rstrip("\n") + "\n")
print("wrote docs/training/policies.md")
PY
