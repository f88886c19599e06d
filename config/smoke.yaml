# CI: the whole DAG end to end in minutes. One map per category, every
# registered planner, 2 runs, 2 % of the budget; tiny sensitivity and
# warm-start studies so that every rule and figure is exercised.
experiment: smoke
description: one map per category, every planner, 2 runs, 2 % of MaxFEs
planners: all
# the paper-literal RL variants run in the rl study only; DQSMODE-first-learning and DWA-coarse-plan
# (earlier defaults), DWA-noplan (no suite uses it) and CMAES-cma (the cma-based CMAES) by name only
exclude_planners: [QSMODE-literal, DQSMODE-literal, DQSMODE-first-learning, DWA-coarse-plan, DWA-noplan, CMAES-cma]
maps: [M1, M3, M14, M22, M45]
runs: 2
base_seed: 2025
budget_scale: 0.02
maps_per_job: 5
cost: {spline_points: 100, beta: 100, violation_mode: sum, charge_reward_queries: false}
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
    planner: DQSMODE
    maps: [M14, M22]
    runs: 1
    maps_per_job: 2
  rl:
    enabled: true
    maps: [M14, M22]
    runs: 1
    maps_per_job: 2
    reference: MODE
    figure_maps: [M14, M22]
    configurations:
      - {name: MODE, planner: MODE}
      - {name: QSMODE-literal, planner: QSMODE-literal}
      - {name: QSMODE, planner: QSMODE}
      - {name: DQSMODE-literal, planner: DQSMODE-literal}
      - {name: DQSMODE, planner: DQSMODE}
      - {name: literal+cells, planner: QSMODE-literal, settings: {mode2_transitions: cells}}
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
    maps: [M1, M3, M14, M22, M45]
report:
  violin_exclude: [BAS, CMAES, PSO]
  convergence_top: 7
