# The full budget in a quarter of an hour: all 50 maps, every registered
# planner, 3 runs, the full MaxFEs; no P_rl sensitivity grid and no
# warm-start study (the paper experiment, config/paper.yaml, has both).
# The Page test (DQSMODE against MODE) is kept: MODE runs as every planner.
experiment: full
description: all 50 maps, every planner, 3 runs, full MaxFEs, no sensitivity or warm-start study
planners: all
# the paper-literal RL variants run in the rl study only; DQSMODE-first-learning and DWA-coarse-plan
# (earlier defaults), DWA-noplan (no suite uses it) and CMAES-cma (the cma-based CMAES) by name only
exclude_planners: [QSMODE-literal, DQSMODE-literal, DQSMODE-first-learning, DWA-coarse-plan, DWA-noplan, CMAES-cma]
maps: all
runs: 3
base_seed: 2025
budget_scale: 1.0
# one job per (planner, 10 maps); the classical planners cover all 50 maps
maps_per_job: {default: 10, classical: 50}
cost: {spline_points: 100, beta: 100, violation_mode: sum, charge_reward_queries: false}
studies:
  sensitivity:
    enabled: false
  warm_start:
    enabled: false
  # set explicitly: a study left out would be taken from config/quick.yaml, the default configfile
  rl:
    enabled: false
suites:
  metaheuristics:
    algorithms: [GA, DE, SA, PSO, ABC, CSO, CSOA, FA, BAS, TLBO, GWO, MFO, WOA, HHO, CMAES, IMODEII, QSMODE, DQSMODE]
    reference: DQSMODE
    paper_table: table2
  classical:
    algorithms: [A*, Dijkstra, RRT, RRT*, APF, DWA, QSMODE, DQSMODE]
    reference: DQSMODE
    paper_table: table4
  table3:
    algorithms: [A*, Dijkstra, RRT, RRT*, APF, DWA, QSMODE, DQSMODE]
  page:
    a: DQSMODE
    b: MODE
    maps: [M3, M8, M14, M16, M22, M24, M30, M37, M45, M49]
report:
  violin_exclude: [BAS, CMAES, PSO]
  convergence_top: 7
