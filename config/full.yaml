# The full budget in a quarter of an hour: all 50 maps, every registered
# planner, 3 runs, the full MaxFEs; no P_rl sensitivity grid and no
# warm-start study (the paper experiment, config/paper.yaml, has both).
# The Page test (DQSMODE against MODE) is kept: MODE runs as every planner.
experiment: full
description: all 50 maps, every planner, 3 runs, full MaxFEs, no sensitivity or warm-start study
planners: all
# every planner registered for the main study (`python -m rp2b planners`: studies)
maps: all
runs: 3
base_seed: 2025
budget_scale: 1.0
# one job per (planner, 10 maps); the classical planners cover all 50 maps
maps_per_job: {default: 10, classical: 50}
studies:
  # the paper-like readings of docs/fidelity.md in their planners' places (the report's paper-like tau);
  # the other studies are off (the defaults)
  fidelity:
    enabled: true
# suites and report: the defaults (rp2b/data/experiment_defaults.yaml)
