# The README's main job: every table and figure on one laptop. All 50 maps,
# every registered planner, 3 runs, 10 % of the budget; a reduced P_rl
# sensitivity grid and a small warm-start study.
experiment: quick
description: all 50 maps, every planner, 3 runs, 10 % of MaxFEs
planners: all
# every planner registered for the main study (`python -m rp2b planners`: studies)
maps: all
runs: 3
base_seed: 2025
budget_scale: 0.1
maps_per_job: {default: 10, classical: 50}
studies:
  sensitivity:
    enabled: true
    planner: DQSMODE
    maps: [M3, M8, M14, M16, M22, M24, M30, M37, M45, M49]
    runs: 2
    maps_per_job: 10
    p_rl_init: [0.1, 0.5, 0.9]
    p_rl_min: [0.0, 0.1]
  warm_start:
    enabled: true
    maps: [M16, M22, M24, M49]
    runs: 2
    maps_per_job: 4
  # the paper-like readings of docs/fidelity.md in their planners' places (the report's paper-like tau)
  fidelity:
    enabled: true
  rl:
    enabled: true
    maps: [M2, M3, M8, M16, M22, M30, M37, M40, M45, M49]
    runs: 2
    maps_per_job: 10
    reference: MODE
    figure_maps: [M3, M16, M22, M30, M45, M49]
    # the configurations of the defaults (rp2b/data/experiment_defaults.yaml), on common seeds
# suites and report: the defaults (rp2b/data/experiment_defaults.yaml)
