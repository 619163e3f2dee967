#!/usr/bin/env bash
# Chooses a run's network by a longer validation than the run's own (selection rule B, fixed
# 2026-12-22 before any network was flown under it; docs/training/README.md, "4. Table VI
# over seeds"):
#   every network the run kept (runs/NAME/networks/ep-NNNNNN.json, one per validation point)
#   from episode FROM on (default: the second half of the run, episodes/2) is flown on the
#   first MISSIONS (default 2 000) missions of the validation seed; the highest SR wins, ties
#   going to the higher DR, then the shorter mission time (the trainer's own key). The test
#   seed is not touched: it reports afterwards, as for every other network.
# Before that, each candidate is flown on the run's own validation missions (the first
# eval_episodes of the validation seed) and must repeat its eval.csv row to the digit: this
# proves the script flies the run's validation world (generator, seed, environment).
# Writes runs/NAME/selection.csv (one row per candidate) and runs/NAME/policy-selected.json
# (a copy of the chosen network), and prints a Markdown table.
# Usage: scripts/select-network.sh NAME...   (FROM=, MISSIONS=, RUNS= override the defaults)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="${BIN:-target/release/trainer-cli}"
RUNS="${RUNS:-runs}"
MISSIONS="${MISSIONS:-2000}"
[ $# -gt 0 ] || { echo "usage: scripts/select-network.sh NAME..." >&2; exit 2; }
[ -x "$BIN" ] || cargo build --release --workspace --all-targets --locked
# The trainer's validation seed (trainer/src/train/export.rs, VALIDATION_SEED 0x5eed_0a11d).
VALIDATION_SEED=$((0x5eed0a11d))
for name in "$@"; do
  dir="$RUNS/$name"
  [ -d "$dir/networks" ] || { echo "$dir/networks: no kept networks (trained before e43f9be?)" >&2; exit 1; }
  # The run's validation missions and world, from its config (S1-style runs: the generator's
  # ranges as flags; a run with random zones or random deadlines is refused, not guessed).
  read -r episodes eval_n nmin nmax omin omax dmin dmax deadline < <(python3 - "$dir/config.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
g = c["generator"]
if g.get("random_zones") or c.get("deadline_range"):
    sys.exit(f"{sys.argv[1]}: random zones or deadlines: not supported by select-network.sh")
print(c["episodes"], c["eval_episodes"], g["nodes"]["min"], g["nodes"]["max"], g["others"]["min"],
      g["others"]["max"], g["data"]["min"], g["data"]["max"], g["deadline_s"])
PY
  )
  from="${FROM:-$((episodes / 2))}"
  python3 -c "import json;json.dump(json.load(open('$dir/config.json'))['env'],open('$dir/.select-env.json','w'))"
  ranges=(--nodes "$nmin" "$nmax" --others "$omin" "$omax" --data "$dmin" "$dmax" --deadline "$deadline")
  out="$dir/selection.csv"
  echo "episode,own_sr,own_dr,sr,dr,cr,zone_rate,mission_time_s,sr_lo,sr_hi" > "$out"
  for file in "$dir"/networks/ep-*.json; do
    e=$(basename "$file" .json); e=$((10#${e#ep-}))
    [ "$e" -ge "$from" ] || continue
    flags=(--policy d3qn --weights "$file" --seed "$VALIDATION_SEED" --config "$dir/.select-env.json" "${ranges[@]}" --json)
    own=$("$BIN" eval "${flags[@]}" --random "$eval_n" | tr -d "\n")
    long=$("$BIN" eval "${flags[@]}" --random "$MISSIONS" | tr -d "\n")
    python3 - "$dir/eval.csv" "$e" "$own" "$long" >> "$out" <<'PY'
import csv, json, sys
log, e, own, long = sys.argv[1], int(sys.argv[2]), json.loads(sys.argv[3]), json.loads(sys.argv[4])
row = next((r for r in csv.DictReader(open(log)) if int(r["episode"]) == e), None)
if row is None:
    sys.exit(f"{log}: no row for episode {e}")
if f"{own['sr']:.4f}" != row["sr"] or f"{own['cr']:.4f}" != row["cr"]:
    sys.exit(f"{log}, episode {e}: the run's validation gave SR {row['sr']} CR {row['cr']}, "
             f"flying it again gave {own['sr']:.4f} {own['cr']:.4f}: not the run's validation world")
dr = 0.0 if long["dr"] is None else long["dr"]
mt = 1e9 if long["mission_time_s"] is None else long["mission_time_s"]
lo, hi = long["sr_ci95"]
print(f"{e},{row['sr']},{row['dr']},{long['sr']:.4f},{dr:.4f},{long['cr']:.4f},"
      f"{long['zone_rate']:.4f},{mt:.2f},{lo:.4f},{hi:.4f}")
PY
  done
  rm -f "$dir/.select-env.json"
  python3 - "$out" "$dir" "$name" "$MISSIONS" <<'PY'
import csv, shutil, sys
path, d, name, missions = sys.argv[1:]
rows = list(csv.DictReader(open(path)))
if not rows:
    sys.exit(f"{path}: no candidates")
key = lambda r: (float(r["sr"]), float(r["dr"]), -float(r["mission_time_s"]))
best = max(rows, key=key)
ep = int(best["episode"])
shutil.copyfile(f"{d}/networks/ep-{ep:06d}.json", f"{d}/policy-selected.json")
print(f"\n{name}: {len(rows)} candidates (episodes {rows[0]['episode']}-{rows[-1]['episode']}), "
      f"{missions} validation missions each; chosen: episode {ep} -> {d}/policy-selected.json\n")
print(f"| episode | the run's own validation SR / DR | SR [95 % CI] ({missions}) | DR | CR | zones | |")
print("|---|---|---|---|---|---|---|")
for r in rows:
    mark = "chosen" if r is best else ""
    print(f"| {r['episode']} | {100*float(r['own_sr']):.2f} / {100*float(r['own_dr']):.2f} | "
          f"{100*float(r['sr']):.2f} [{100*float(r['sr_lo']):.2f}, {100*float(r['sr_hi']):.2f}] | "
          f"{100*float(r['dr']):.2f} | {100*float(r['cr']):.2f} | {100*float(r['zone_rate']):.2f} | {mark} |")
PY
done
