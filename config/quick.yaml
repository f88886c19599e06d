# The README's main job: every table and figure on one laptop. All 50 maps,
# every registered planner, 3 runs, 10 % of the budget; a reduced P_rl
# sensitivity grid and a small warm-start study.
experiment: quick
description: all 50 maps, every planner, 3 runs, 10 % of MaxFEs
planners: all
# the paper-literal RL variants run in the rl study only; DQSMODE-first-learning and DWA-coarse-plan
# (earlier defaults), DWA-noplan (no suite uses it) and CMAES-cma (the cma-based CMAES) by name only
exclude_planners: [QSMODE-literal, DQSMODE-literal, DQSMODE-first-learning, DWA-coarse-plan, DWA-noplan, CMAES-cma]
maps: all
runs: 3
base_seed: 2025
budget_scale: 0.1
maps_per_job: {default: 10, classical: 50}
cost: {spline_points: 100, beta: 100, violation_mode: sum, charge_reward_queries: false}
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
    planner: DQSMODE
    maps: [M16, M22, M24, M49]
    runs: 2
    maps_per_job: 4
  rl:
    enabled: true
    maps: [M2, M3, M8, M16, M22, M30, M37, M40, M45, M49]
    runs: 2
    maps_per_job: 10
    reference: MODE
    figure_maps: [M3, M16, M22, M30, M45, M49]
    # every configuration runs on the same seeds (common random numbers); names are labels
    configurations:
      - {name: MODE, planner: MODE}
      - {name: QSMODE-literal, planner: QSMODE-literal}
      - {name: QSMODE, planner: QSMODE}
      - {name: DQSMODE-literal, planner: DQSMODE-literal}
      - {name: DQSMODE, planner: DQSMODE}
      # one learning setting switched on in the literal QSMODE
      - {name: literal+cells, planner: QSMODE-literal, settings: {mode2_transitions: cells}}
      - {name: literal+pessimistic, planner: QSMODE-literal, settings: {q_init: pessimistic}}
      - {name: literal+backward, planner: QSMODE-literal, settings: {update_order: backward}}
      - {name: literal+no_revisit, planner: QSMODE-literal, settings: {rollout_rule: no_revisit}}
      - {name: literal+reward_table, planner: QSMODE-literal, settings: {reward_table: true}}
      # one learning setting switched off in the learning QSMODE
      - {name: QSMODE-cells, planner: QSMODE, settings: {mode2_transitions: waypoints}}
      - {name: QSMODE-pessimistic, planner: QSMODE, settings: {q_init: zero}}
      - {name: QSMODE-backward, planner: QSMODE, settings: {update_order: forward}}
      - {name: QSMODE-no_revisit, planner: QSMODE, settings: {rollout_rule: stay}}
      - {name: QSMODE-reward_table, planner: QSMODE, settings: {reward_table: false}}
      - {name: QSMODE+prefix_chains, planner: QSMODE, settings: {chain_paths: all}}
      # one setting of the learning DQSMODE's network switched back to the first learning configuration
      - {name: DQSMODE-replay_known, planner: DQSMODE, settings: {dqn_known: experienced}}
      - {name: DQSMODE-held_chains, planner: DQSMODE, settings: {dqn_chain_store: once}}
      - {name: DQSMODE-paper_memory, planner: DQSMODE, settings: {replay_memory: 20000, batch_size: 128}}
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
