# Sourced by scripts/bench-eval.sh and scripts/bench-eval-corun.sh: the eval both time and the
# Python + RVO2 peer's matching work.

# bench_eval_args PRESET MISSIONS: sets the array `bench_eval` to trainer-cli's arguments (the
# shipped d3qn-s1, MISSIONS random missions of the test seed at J = 20, one thread) and
# `bench_substeps` to the peer's RVO2 steps a step in PRESET (calibrated: five, else one).
bench_eval_args() {
  bench_eval=(eval --policy d3qn --weights docs/training/d3qn-s1/policy.json --random "$2" --seed 2
    --others 20 20 --others-preset "$1" --threads 1 --json)
  bench_substeps=1
  if [ "$1" = calibrated ]; then bench_substeps=5; fi
}

# bench_steps: the steps an eval report on stdin flew (dt = 1 s: the mission times summed,
# within one step a mission).
bench_steps() {
  python3 -c 'import json, sys; r = json.load(sys.stdin); print(round(r["episodes"] * r["mission_time_s"]))'
}
