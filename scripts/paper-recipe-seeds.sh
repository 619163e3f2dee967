# Sourced by scripts/train-policies.sh, scripts/ship-policies.sh and scripts/table-vi-seeds.sh:
# the seeds that Table VI's four algorithms have at the paper's recipe and its 10 000 episodes
# (runs ALGO-s1-long for seed 1, ALGO-s1-long-seedN beyond; docs/training/README.md, "4. Table VI
# over seeds"). A new seed is added here once, then trained, chosen and documented.
# D3QN and Dueling DQN (paired by seed for D3QN - Dueling DQN):
PAPER_SEEDS_D3QN_DUELING="1 2 3 4 5 6 7 8 9 10 11"
# DDQN and DQN (paired by seed for DDQN - DQN):
PAPER_SEEDS_DDQN_DQN="1 2 3 4 5 6 7 8 9"

# The runs beyond seed 1, pair by pair, seed by seed.
paper_recipe_seed_runs() {
  local s
  for s in $PAPER_SEEDS_D3QN_DUELING; do
    [ "$s" = 1 ] || echo "d3qn-s1-long-seed$s dueling-s1-long-seed$s"
  done
  for s in $PAPER_SEEDS_DDQN_DQN; do
    [ "$s" = 1 ] || echo "ddqn-s1-long-seed$s dqn-s1-long-seed$s"
  done
}
