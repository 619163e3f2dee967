#!/usr/bin/env bash
# Distils the shipped ensemble (for the d3qn-s3-distilled-* recipes, the α3 100 S3 policy: TEACHER_S3) into single networks of
# the paper's shape (`trainer-cli distil`, beyond the paper), two at a time. Each run writes runs/NAME/round-K.json (one
# network a round), runs/NAME/distil.csv and runs/NAME/student.json (the last round); a run
# takes 8-10 minutes with another beside it (in S3 about 8 alone). scripts/ship-policies.sh then ships the round
# that 5 000 validation missions chose among the recipe's seeds (DISTILLED there). Logs: runs/logs/NAME.log.
# Usage: scripts/distil-policies.sh [NAME...]   (default: all)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=target/release/trainer-cli
# The whole workspace (`-p trainer-cli` alone resolves other features and rebuilds burn).
[ -x "$BIN" ] || cargo build --release --workspace --all-targets --locked
mkdir -p runs/logs
TEACHER=docs/training/d3qn-s1-guarded-dqfd-ensemble/policy.json
# Ten rounds of 2 000 missions (round 0 flown by the teacher), 5 % random actions, four passes
# over the data after each round, the ranking loss at weight 1.
COMMON="--rounds 10 --missions 2000 --epsilon 0.05 --epochs 4 --ranking 1 --validate 500"
declare -A ARGS=(
  # The shipped recipe: the ensemble as it flies behind the shield, on missions with J 2-20
  # (its refused actions labelled below its allowed ones): a plain student that learned where
  # the shield would have refused. Three seeds (data missions and initial weights); seed 11 ran
  # as runs/distil-d (same flags). d3qn-s1-distilled is the best round of the three
  # (DISTILLED in scripts/ship-policies.sh).
  [d3qn-s1-distilled-seed11]="--seed 11 $COMMON --shielded-teacher --others 2 20"
  [d3qn-s1-distilled-seed12]="--seed 12 $COMMON --shielded-teacher --others 2 20"
  [d3qn-s1-distilled-seed13]="--seed 13 $COMMON --shielded-teacher --others 2 20"
  # The shipped recipe's student blind to the other UAVs (beyond the paper's "without collision
  # avoidance" baseline: the same paths without the avoidance), seed 13 as d3qn-s1-distilled;
  # and the same with the teacher flying plain (documented only).
  [d3qn-noca-s1-distilled]="--seed 13 $COMMON --shielded-teacher --others 2 20 --blind"
  [d3qn-noca-s1-distilled-plain-teacher]="--seed 13 $COMMON --others 2 20 --blind"
  # Ablations (documented, not shipped): the ensemble as it flies plain, J 2-10 (ran as
  # runs/distil-c); the same without the ranking loss (runs/distil-a), and on J 2-20
  # (runs/distil-b). Those two ran before the ranking loss existed: --ranking 0 is that code.
  [d3qn-s1-distilled-plain-teacher]="--seed 11 $COMMON"
  [d3qn-s1-distilled-no-ranking]="--seed 11 $COMMON --ranking 0"
  [d3qn-s1-distilled-no-ranking-j20]="--seed 11 $COMMON --ranking 0 --others 2 20"
  # Setting S3 (T_t 200 s, S3's rewards: the teacher's file), beyond the paper: the α3 100 S3
  # policy (TEACHER_S3) as it flies behind the shield, distilled into a plain student as
  # d3qn-s1-distilled's recipe does; three seeds (12 ran after the choice, to measure the
  # recipe's spread).
  [d3qn-s3-distilled-seed13]="--seed 13 $COMMON --shielded-teacher --others 2 20"
  [d3qn-s3-distilled-seed11]="--seed 11 $COMMON --shielded-teacher --others 2 20"
  [d3qn-s3-distilled-seed12]="--seed 12 $COMMON --shielded-teacher --others 2 20"
  # Setting S3's missions (T_t 200 s) flown by the S1 ensemble (TEACHER) behind the shield, for
  # a student recorded as S3: the teacher that collects (DR 99.5 % behind the shield at J = 20,
  # T_t 200, against the α3 100 policy's 82 %). The S1 recipe's rewards already have S3's α2 50;
  # S3's buffer d_b 10 is played by the shield's margin (2, the default, and 4: worse on the
  # validation seed, CR 3.4-5.4 % at J = 20 against 2.5-3.6 %). Three seeds at margin 2; the
  # variants of seed 12 below were compared at J = 20, and d3qn-s3-ensemble-taught is the
  # --noise 5 --shield-gap 30 recipe's best round (seed 11's round 8; DISTILLED in
  # scripts/ship-policies.sh).
  [d3qn-s3-ensemble-taught-seed13]="--seed 13 $COMMON --shielded-teacher --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-seed11]="--seed 11 $COMMON --shielded-teacher --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-seed12]="--seed 12 $COMMON --shielded-teacher --others 2 20 --setting s3"
  # The same (seed 12, the chosen seed) with the states where the shield refused an action
  # counted 3 and 6 times in each pass (--refused-weight): the student sees the shield's
  # boundary, where its collisions come from, more often.
  [d3qn-s3-ensemble-taught-rw3-seed12]="--seed 12 $COMMON --shielded-teacher --refused-weight 3 --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-rw6-seed12]="--seed 12 $COMMON --shielded-teacher --refused-weight 6 --others 2 20 --setting s3"
  # The same (seed 12) with the student sensing the other UAVs with noise, u drawn per
  # mission in [0, 5] on positions and velocities, the teacher labelling the clean state
  # (--noise; Table V).
  [d3qn-s3-ensemble-taught-noise5-seed12]="--seed 12 $COMMON --shielded-teacher --noise 5 --others 2 20 --setting s3"
  # The same (seed 12) with the shield's refused actions labelled 30 below the worst allowed
  # one (--shield-gap; default 5).
  [d3qn-s3-ensemble-taught-gap30-seed12]="--seed 12 $COMMON --shielded-teacher --shield-gap 30 --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-m4-seed13]="--seed 13 $COMMON --shielded-teacher --shield-margin 4 --others 2 20 --setting s3"
  # Noise and the wider gap together (the shipped recipe: seeds 12, 13 and 11 below;
  # d3qn-s3-ensemble-taught is seed 11's round 8, DISTILLED in scripts/ship-policies.sh), noise
  # up to 10 and gap 100 (no better at J = 20 on the validation seed), dense traffic only in the
  # data missions (J 10-20: no better), and the noise-5 recipe's other seeds (not run).
  [d3qn-s3-ensemble-taught-noise5-gap30-seed12]="--seed 12 $COMMON --shielded-teacher --noise 5 --shield-gap 30 --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-noise10-seed12]="--seed 12 $COMMON --shielded-teacher --noise 10 --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-noise5-seed11]="--seed 11 $COMMON --shielded-teacher --noise 5 --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-noise5-seed13]="--seed 13 $COMMON --shielded-teacher --noise 5 --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-noise5-gap30-seed13]="--seed 13 $COMMON --shielded-teacher --noise 5 --shield-gap 30 --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-noise5-gap30-dense-seed12]="--seed 12 $COMMON --shielded-teacher --noise 5 --shield-gap 30 --others 10 20 --setting s3"
  [d3qn-s3-ensemble-taught-noise5-gap30-seed11]="--seed 11 $COMMON --shielded-teacher --noise 5 --shield-gap 30 --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-noise5-gap100-seed12]="--seed 12 $COMMON --shielded-teacher --noise 5 --shield-gap 100 --others 2 20 --setting s3"
  # The same with a more cautious teacher: its shield keeps 3 or 4 units to a sensed UAV over the
  # next step (default 2), so the student's boundary, where its imitation errs, lies further out.
  [d3qn-s3-ensemble-taught-noise5-gap30-margin3-seed12]="--seed 12 $COMMON --shielded-teacher --noise 5 --shield-gap 30 --shield-margin 3 --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-noise5-gap30-margin4-seed12]="--seed 12 $COMMON --shielded-teacher --noise 5 --shield-gap 30 --shield-margin 4 --others 2 20 --setting s3"
  # The shipped recipe with a student that observes every sensed UAV's clearance per action
  # (layout guarded-all), not only the two in its neighbour slots: what the teacher's shield
  # checks, so the shield's refusals can be told from the student's own observation.
  [d3qn-s3-ensemble-taught-noise5-gap30-all-seed11]="--seed 11 $COMMON --shielded-teacher --noise 5 --shield-gap 30 --layout guarded-all --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-noise5-gap30-all-seed12]="--seed 12 $COMMON --shielded-teacher --noise 5 --shield-gap 30 --layout guarded-all --others 2 20 --setting s3"
  [d3qn-s3-ensemble-taught-noise5-gap30-all-seed13]="--seed 13 $COMMON --shielded-teacher --noise 5 --shield-gap 30 --layout guarded-all --others 2 20 --setting s3"
  # The S1 recipe (d3qn-s1-distilled-seed11) with the student observing every sensed UAV.
  [d3qn-s1-distilled-all-seed11]="--seed 11 $COMMON --shielded-teacher --layout guarded-all --others 2 20"
  [d3qn-s1-distilled-all-seed12]="--seed 12 $COMMON --shielded-teacher --layout guarded-all --others 2 20"
  [d3qn-s1-distilled-all-seed13]="--seed 13 $COMMON --shielded-teacher --layout guarded-all --others 2 20"
)
# The S3 recipes' teacher (every d3qn-s3-distilled-* recipe; the others distil TEACHER).
TEACHER_S3=docs/training/d3qn-s3-guarded-dqfd-a3-100-long/policy.json
ORDER="d3qn-s1-distilled-seed11 d3qn-s1-distilled-plain-teacher d3qn-s1-distilled-seed12 d3qn-s1-distilled-seed13 d3qn-noca-s1-distilled d3qn-noca-s1-distilled-plain-teacher d3qn-s1-distilled-no-ranking d3qn-s1-distilled-no-ranking-j20 d3qn-s3-distilled-seed13 d3qn-s3-distilled-seed11 d3qn-s3-distilled-seed12 d3qn-s3-ensemble-taught-seed13 d3qn-s3-ensemble-taught-m4-seed13 d3qn-s3-ensemble-taught-seed11 d3qn-s3-ensemble-taught-seed12 d3qn-s3-ensemble-taught-rw3-seed12 d3qn-s3-ensemble-taught-rw6-seed12 d3qn-s3-ensemble-taught-noise5-seed12 d3qn-s3-ensemble-taught-gap30-seed12 d3qn-s3-ensemble-taught-noise5-gap30-seed12 d3qn-s3-ensemble-taught-noise10-seed12 d3qn-s3-ensemble-taught-noise5-seed11 d3qn-s3-ensemble-taught-noise5-seed13 d3qn-s3-ensemble-taught-noise5-gap30-seed13 d3qn-s3-ensemble-taught-noise5-gap30-dense-seed12 d3qn-s3-ensemble-taught-noise5-gap30-seed11 d3qn-s3-ensemble-taught-noise5-gap100-seed12 d3qn-s3-ensemble-taught-noise5-gap30-margin3-seed12 d3qn-s3-ensemble-taught-noise5-gap30-margin4-seed12 d3qn-s3-ensemble-taught-noise5-gap30-all-seed11 d3qn-s3-ensemble-taught-noise5-gap30-all-seed12 d3qn-s3-ensemble-taught-noise5-gap30-all-seed13 d3qn-s1-distilled-all-seed11 d3qn-s1-distilled-all-seed12 d3qn-s1-distilled-all-seed13"
names="${*:-$ORDER}"
run() {
  local name=$1
  [ -n "${ARGS[$name]:-}" ] || { echo "unknown distillation: $name" >&2; return 1; }
  local teacher=$TEACHER
  case $name in d3qn-s3-distilled-*) teacher=$TEACHER_S3 ;; esac
  # shellcheck disable=SC2086 # the flags split into words
  "$BIN" distil "$teacher" --name "$name" --out "runs/$name/student.json" ${ARGS[$name]} > "runs/logs/$name.log" 2>&1 \
    && echo "done $name" || echo "FAILED $name (runs/logs/$name.log)"
}
set -- $names
while [ $# -gt 0 ]; do
  run "$1" &
  if [ $# -gt 1 ]; then run "$2" & shift; fi
  shift
  wait
done
