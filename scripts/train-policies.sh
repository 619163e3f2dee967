#!/usr/bin/env bash
# Trains the seven policies of the paper's tables, d3qn-s1-long and the two extra seeds of d3qn-s1, two runs at a time
# (each run is an actor and a learner thread; two runs keep both cores busy through the
# actors' waits). A run that has a checkpoint resumes. Logs: runs/logs/NAME.log.
# Usage: scripts/train-policies.sh [NAME...]   (default: all, in priority order)
#        PARALLEL=3 scripts/train-policies.sh A B C   (three at once: about 1.5x a pair's time each)
set -euo pipefail
cd "$(dirname "$0")/.."
# The whole workspace, as scripts/test.sh builds it: `-p trainer-cli` alone resolves other
# features and rebuilds burn.
cargo build --release --workspace --all-targets --locked
BIN=target/release/trainer-cli
mkdir -p runs/logs

# The DQfD recipe of the guarded runs (their reward config follows it).
DQFD="--algo d3qn --setting s1 --gamma 0.97 --progress 0.5 --n-step 10 --td-both --demonstrations 500 --demo-share 0.5 --pretrain-steps 5000 --demo-margin 5 5 --validate 500 300 --train-config"
# The shipped DQfD recipe (the demonstrations' share decaying 0.5 -> 0.1 over 8 000 episodes).
DECAY="$DQFD docs/training/exp-dqfd-a1-20-a2-50-a3-50-a4-2.json --demo-share-decay 0.1 8000"
# ... in S3, and there with α3 100 (docs/training/README.md, "S3's zone weight α3").
DECAY_S3="${DECAY/--setting s1/--setting s3}"
DECAY_S3_A3_100="${DECAY_S3/a3-50-a4-2/a3-100-a4-2}"
# The recipe shared by every run (docs/training/README.md says why each value).
COMMON="--gamma 0.95 --validate 500 300"
# 2 000 episodes (ε 0.5 → 0.05 over 1 600) for every run but d3qn-s1-long: the paper's 10 000.
SHORT="--episodes 2000 --epsilon 0.5 0.05 1600"
LONG="--episodes 10000 --epsilon 0.5 0.05 8000"
declare -A ARGS=(
  # d3qn-s1 ran as the experiment k1-a1-10 (same flags, renamed afterwards).
  [d3qn-s1]="--algo d3qn --setting s1 --seed 1 --train-config docs/training/exp-a1-10.json --progress 0.5"
  [d3qn-s1-long]="--algo d3qn --setting s1 --seed 1 --train-config docs/training/exp-a1-10.json --progress 0.5"
  # d3qn-s1-long with the `flagged` observation (a zone flag per action, beyond the paper).
  [d3qn-s1-flagged-long]="--algo d3qn --setting s1 --seed 1 --train-config docs/training/exp-a1-10.json --progress 0.5"
  # ... and with the `guarded` observation (zone flags and the shield's clearance per action).
  [d3qn-s1-guarded-long]="--algo d3qn --setting s1 --seed 1 --train-config docs/training/exp-a1-10.json --progress 0.5"
  # The guarded observation with the planner's demonstrations (d3qn-s1-masked's recipe, flown
  # and trained plain: no --shield-mask), 5 000 episodes.
  [d3qn-s1-guarded-dqfd]="--seed 1 $DQFD docs/training/exp-dqfd-a1-20-a2-50-a3-50.json"
  # The same recipe for 10 000 episodes (ε still 0.1 → 0.01 over the first 4 000): ran as a
  # resume of d3qn-s1-guarded-dqfd's 5 000-episode checkpoint with --episodes 10000, which is
  # the same run (the schedule does not depend on the length; resume is exact).
  [d3qn-s1-guarded-dqfd-long]="--seed 1 $DQFD docs/training/exp-dqfd-a1-20-a2-50-a3-50.json"
  # The guarded DQfD recipe with a stronger deadline term (α4 2, against its timeouts), 5 000 episodes.
  [d3qn-s1-guarded-dqfd-a4-2]="--seed 1 $DQFD docs/training/exp-dqfd-a1-20-a2-50-a3-50-a4-2.json"
  # ... for 10 000 episodes (ran as a resume of d3qn-s1-guarded-dqfd-a4-2's checkpoint, as above).
  [d3qn-s1-guarded-dqfd-a4-2-long]="--seed 1 $DQFD docs/training/exp-dqfd-a1-20-a2-50-a3-50-a4-2.json"
  # The shipped DQfD recipe with the demonstrations' share decaying from 0.5 to 0.1 over 8 000
  # of its 10 000 episodes (the agent's own experience takes over late in the run).
  [d3qn-s1-guarded-dqfd-decay-long]="--seed 1 $DECAY"
  # ... and its two other seeds (is the recipe's SR a property of the recipe or of seed 1?).
  [d3qn-s1-guarded-dqfd-decay-long-seed2]="--seed 2 $DECAY"
  [d3qn-s1-guarded-dqfd-decay-long-seed3]="--seed 3 $DECAY"
  # A fourth seed, the first trained with the zone test's arrival fix (6b9d71b) from its
  # first episode: a member for the ensemble (trainer-cli ensemble) and a candidate itself.
  [d3qn-s1-guarded-dqfd-decay-long-seed4]="--seed 4 $DECAY"
  # Table VI at the shipped recipe: the other three algorithms with d3qn-s1-guarded-dqfd-decay-long's
  # flags and seed (only --algo differs), 10 000 episodes.
  [dueling-s1-guarded-dqfd-decay-long]="--seed 1 ${DECAY/--algo d3qn/--algo dueling}"
  [ddqn-s1-guarded-dqfd-decay-long]="--seed 1 ${DECAY/--algo d3qn/--algo ddqn}"
  [dqn-s1-guarded-dqfd-decay-long]="--seed 1 ${DECAY/--algo d3qn/--algo dqn}"
  # ... and a second seed of each (Table VI's ordering against seed-to-seed spread; D3QN has
  # seeds 1-4 of the recipe above).
  [dueling-s1-guarded-dqfd-decay-long-seed2]="--seed 2 ${DECAY/--algo d3qn/--algo dueling}"
  [ddqn-s1-guarded-dqfd-decay-long-seed2]="--seed 2 ${DECAY/--algo d3qn/--algo ddqn}"
  [dqn-s1-guarded-dqfd-decay-long-seed2]="--seed 2 ${DECAY/--algo d3qn/--algo dqn}"
  # (Started beside the three above on 2026-12-20: four runs at once slowed all of them 2.3x,
  # so it was paused, then stopped at 4 345 episodes when the session ran out; not shipped.)
  [dueling-s1-guarded-dqfd-decay-long-seed3]="--seed 3 ${DECAY/--algo d3qn/--algo dueling}"
  # The same recipe in setting S3 (d_b 10, T_t 200; its α2 = α3 = 50 are S3's own).
  [d3qn-s3-guarded-dqfd-decay-long]="--seed 1 $DECAY_S3"
  # ... with a zone weight of its own (α3 100 > α2 50; 1 000-episode probe: validation SR 83.0 %
  # and zone entries 8.3 % at 1 000 against 66.0 / 19.0 % with α3 50), not yet run to 10 000.
  [d3qn-s3-guarded-dqfd-a3-100-long]="--seed 1 ${DECAY_S3_A3_100}"
  # ... with the demonstrations' share kept at 0.5 (no decay: the α3 50 run's validation fell
  # from 72 to 61 % as the share decayed; is the decay what costs S3?).
  [d3qn-s3-guarded-dqfd-a3-100-fixed-long]="--seed 1 ${DECAY_S3_A3_100% --demo-share-decay 0.1 8000}"
  # ... and the paper's ablation at that recipe: blind to the other UAVs, no collision term
  # (the flag's α2 = 0 wins over the recipe's file); the planner's demonstrations still avoid.
  [d3qn-noca-s1-guarded-dqfd-decay-long]="--seed 1 $DECAY --no-collision-avoidance"
  # The recipe run on to 14 000 episodes (the share stays at 0.1 after 8 000): ran as copies
  # of the seed 1 and seed 2 runs resumed with --episodes 14000 (the same schedule; the zone
  # test's arrival fix, 6b9d71b, landed between, so their last 4 000 episodes saw the fixed flags).
  [d3qn-s1-guarded-dqfd-decay-14k]="--seed 1 $DECAY"
  [d3qn-s1-guarded-dqfd-decay-14k-seed2]="--seed 2 $DECAY"
  # The shipped DQfD recipe with a turn penalty (0.5 per radian of heading change: smooth
  # flight, against its loitering), 10 000 episodes.
  [d3qn-s1-guarded-dqfd-turn-long]="--seed 1 $DQFD docs/training/exp-dqfd-a1-20-a2-50-a3-50-a4-2-turn-0.5.json"
  [d3qn-s1-guarded-long-seed2]="--algo d3qn --setting s1 --seed 2 --train-config docs/training/exp-a1-10.json --progress 0.5"
  [d3qn-s1-guarded-long-seed3]="--algo d3qn --setting s1 --seed 3 --train-config docs/training/exp-a1-10.json --progress 0.5"
  # d3qn-s3's recipe with the guarded observation (2 000 episodes).
  [d3qn-s3-guarded]="--algo d3qn --setting s3 --seed 1 --train-config docs/training/exp-s3-progress2-timeout50-nonterminal.json --progress 2"
  # Table VI at the paper's length: d3qn-s1-long's flags with the other three algorithms (ran
  # 2026-12-21, trainer 51c477a, three at once: 54 minutes each).
  [dqn-s1-long]="--algo dqn --setting s1 --seed 1 --train-config docs/training/exp-a1-10.json --progress 0.5"
  [ddqn-s1-long]="--algo ddqn --setting s1 --seed 1 --train-config docs/training/exp-a1-10.json --progress 0.5"
  [dueling-s1-long]="--algo dueling --setting s1 --seed 1 --train-config docs/training/exp-a1-10.json --progress 0.5"
  [dqn-s1]="--algo dqn --setting s1 --seed 1 --train-config docs/training/exp-a1-10.json --progress 0.5"
  [ddqn-s1]="--algo ddqn --setting s1 --seed 1 --train-config docs/training/exp-a1-10.json --progress 0.5"
  [dueling-s1]="--algo dueling --setting s1 --seed 1 --train-config docs/training/exp-a1-10.json --progress 0.5"
  [d3qn-noca-s1]="--algo d3qn --setting s1 --seed 1 --train-config docs/training/exp-a1-10.json --progress 0.5 --no-collision-avoidance"
  # S2 and S3 ran as d3qn-s2-c and d3qn-s3-c (these flags): the variant with the best
  # validation SR among three (docs/training/README.md).
  [d3qn-s3]="--algo d3qn --setting s3 --seed 1 --train-config docs/training/exp-s3-progress2-timeout50-nonterminal.json --progress 2"
  [d3qn-s2]="--algo d3qn --setting s2 --seed 1 --train-config docs/training/exp-s3-progress2-timeout50-nonterminal.json --progress 2"
  [d3qn-s1-seed2]="--algo d3qn --setting s1 --seed 2 --train-config docs/training/exp-a1-10.json --progress 0.5"
  [d3qn-s1-seed3]="--algo d3qn --setting s1 --seed 3 --train-config docs/training/exp-a1-10.json --progress 0.5"
)
# The paper's recipe at 10 000 episodes beyond seed 1, one run per algorithm and seed
# (scripts/paper-recipe-seeds.sh lists the seeds; docs/training/README.md says why each pair got
# its seeds). Seeds 4 and up of D3QN and Dueling DQN, and 2 and up of DDQN and DQN once trained
# again, were run by a build that keeps every validated network (runs/NAME/networks/), so that
# scripts/select-network.sh's longer validation can choose among them too.
source scripts/paper-recipe-seeds.sh
for run in $(paper_recipe_seed_runs); do
  algo=${run%%-s1-long-seed*}
  ARGS[$run]="--algo $algo --setting s1 --seed ${run##*-seed} --train-config docs/training/exp-a1-10.json --progress 0.5"
done
ORDER=(d3qn-s1 d3qn-s1-long dqn-s1 ddqn-s1 dueling-s1 d3qn-noca-s1 d3qn-s3 d3qn-s2 d3qn-s1-seed2 d3qn-s1-seed3)
# The 10 000-episode runs of the other three algorithms (Table VI at the paper's length:
# dueling-s1-long ddqn-s1-long dqn-s1-long) are not in the default order: name them.
[ $# -gt 0 ] && ORDER=("$@")

for name in "${ORDER[@]}"; do
  [ -n "${ARGS[$name]:-}" ] || { echo "unknown run $name" >&2; exit 2; }
  if [ -f "runs/$name/checkpoint/actor.json" ]; then
    extend=""
    case $name in *-dqfd*-long|*-dqfd*-long-seed*) extend="--episodes 10000" ;;
      *-dqfd-decay-14k*) extend="--episodes 14000" ;; esac
    echo "$BIN train --name $name --resume $extend --quiet"
  else
    length=$SHORT
    case $name in *-long|*-long-seed*) length=$LONG ;; esac
    common=$COMMON
    case $name in *-dqfd*-long|*-dqfd*-long-seed*) length="--episodes 10000 --epsilon 0.1 0.01 4000"; common="" ;;
      *-dqfd-decay-14k*) length="--episodes 14000 --epsilon 0.1 0.01 4000"; common="" ;;
      *-dqfd*) length="--episodes 5000 --epsilon 0.1 0.01 4000"; common="" ;; esac
    layout=mapped
    case $name in *-flagged*) layout=flagged ;; *-guarded*) layout=guarded ;; esac
    echo "$BIN train --name $name ${ARGS[$name]} --layout $layout $common $length --quiet"
  fi
done | xargs -P "${PARALLEL:-2}" -I{} bash -c 'cmd="{}"; name=$(echo "$cmd" | sed -E "s/.*--name ([^ ]+).*/\1/"); echo "start $name: $cmd"; $cmd >>"runs/logs/$name.log" 2>&1 && echo "done $name" || echo "FAILED $name (see runs/logs/$name.log)"'
