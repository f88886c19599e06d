# CI: the whole DAG end to end in minutes. One map per category, every
# registered planner, 2 runs, 2 % of the budget; tiny sensitivity and
# warm-start studies so that every rule and figure is exercised.
experiment: smoke
description: one map per category, every planner, 2 runs, 2 % of MaxFEs
planners: all
# every planner registered for the main study (`python -m rp2b planners`: studies)
maps: [M1, M3, M14, M22, M45]
runs: 2
base_seed: 2025
budget_scale: 0.02
maps_per_job: 5
studies:
  sensitivity:
    enabled: true
    planner: DQSMODE
    maps: [M3, M22]
    runs: 2
    maps_per_job: 2
    p_rl_init: [0.1, 0.5]
    p_rl_min: [0.0, 0.1]
  warm_start:
    enabled: true
    maps: [M14, M22]
    runs: 1
    maps_per_job: 2
  # the paper-like readings of docs/fidelity.md in their planners' places (the report's paper-like tau)
  fidelity:
    enabled: true
  rl:
    enabled: true
    maps: [M14, M22]
    runs: 1
    maps_per_job: 2
    reference: MODE
    figure_maps: [M14, M22]
    configurations: [MODE, QSMODE-literal, QSMODE, DQSMODE-literal, DQSMODE, literal+cells]
# suites and report: the defaults (rp2b/data/experiment_defaults.yaml), the Page test on these maps
suites:
  page:
    maps: [M1, M3, M14, M22, M45]
