# One-command reproduction of the paper: all 50 maps, every registered
# planner, 30 runs, the full budget; the P_rl sensitivity study (20
# configurations x 50 maps x 8 runs of DQSMODE, Section 6.1), the Page test
# data (DQSMODE and MODE traces, Section 6.2) and the warm-start runs.
experiment: paper
description: all 50 maps, every planner, 30 runs, full MaxFEs, sensitivity, Page test, warm start
planners: all
# the paper-literal RL variants run in the rl study only; DQSMODE-first-learning and DWA-coarse-plan
# (earlier defaults), DWA-noplan (no suite uses it) and CMAES-cma (the cma-based CMAES) by name only
exclude_planners: [QSMODE-literal, DQSMODE-literal, DQSMODE-first-learning, DWA-coarse-plan, DWA-noplan, CMAES-cma]
maps: all
runs: 30
base_seed: 2025
budget_scale: 1.0
# one job per (planner, 10 maps) looping over its 30 runs: about 330 job processes, whose start-up
# (0.9 s each) is under 2 % of the work, and a job takes at most a few minutes, so the last jobs do
# not leave a core idle for long; the classical planners take milliseconds to seconds per run, so
# their jobs cover all 50 maps
maps_per_job: {default: 10, classical: 50}
cost: {spline_points: 100, beta: 100, violation_mode: sum, charge_reward_queries: false}
studies:
  sensitivity:
    enabled: true
    planner: DQSMODE
    maps: all
    runs: 8
    maps_per_job: 10
    p_rl_init: [0.1, 0.3, 0.5, 0.7, 0.9]
    p_rl_min: [0.0, 0.01, 0.05, 0.1]
  warm_start:
    enabled: true
    planner: DQSMODE
    maps: all
    runs: 5
    maps_per_job: 10
  # the rl study is ours, not the paper's (docs/study_rl.md): the five configurations on all 50 maps x 3
  # runs; each single-setting ablation on 16 maps x 2 runs (the first 2 seeds of the same maps), enough
  # for a Holm-corrected Wilcoxon test over 18 comparisons to detect an effect of one sign on about
  # 13 of the 16 maps (on 8 maps no p-value could pass Holm's threshold). docs/paper_run.md: its cost.
  rl:
    enabled: true
    maps: all
    runs: 3
    maps_per_job: 10
    reference: MODE
    figure_maps: [M3, M8, M16, M22, M30, M37, M40, M49]
    # every configuration runs on the same seeds (common random numbers); names are labels
    configurations:
      - {name: MODE, planner: MODE}
      - {name: QSMODE-literal, planner: QSMODE-literal}
      - {name: QSMODE, planner: QSMODE}
      - {name: DQSMODE-literal, planner: DQSMODE-literal}
      - {name: DQSMODE, planner: DQSMODE}
      # one learning setting switched on in the literal QSMODE
      - {name: literal+cells, planner: QSMODE-literal, settings: {mode2_transitions: cells},
         maps: &ablation_maps [M3, M8, M11, M14, M16, M19, M22, M24, M27, M30, M33, M37, M40, M45, M49, M50], runs: 2}
      - {name: literal+pessimistic, planner: QSMODE-literal, settings: {q_init: pessimistic}, maps: *ablation_maps, runs: 2}
      - {name: literal+backward, planner: QSMODE-literal, settings: {update_order: backward}, maps: *ablation_maps, runs: 2}
      - {name: literal+no_revisit, planner: QSMODE-literal, settings: {rollout_rule: no_revisit}, maps: *ablation_maps, runs: 2}
      - {name: literal+reward_table, planner: QSMODE-literal, settings: {reward_table: true}, maps: *ablation_maps, runs: 2}
      # one learning setting switched off in the learning QSMODE
      - {name: QSMODE-cells, planner: QSMODE, settings: {mode2_transitions: waypoints}, maps: *ablation_maps, runs: 2}
      - {name: QSMODE-pessimistic, planner: QSMODE, settings: {q_init: zero}, maps: *ablation_maps, runs: 2}
      - {name: QSMODE-backward, planner: QSMODE, settings: {update_order: forward}, maps: *ablation_maps, runs: 2}
      - {name: QSMODE-no_revisit, planner: QSMODE, settings: {rollout_rule: stay}, maps: *ablation_maps, runs: 2}
      - {name: QSMODE-reward_table, planner: QSMODE, settings: {reward_table: false}, maps: *ablation_maps, runs: 2}
      - {name: QSMODE+prefix_chains, planner: QSMODE, settings: {chain_paths: all}, maps: *ablation_maps, runs: 2}
      # one setting of the learning DQSMODE's network switched back to the first learning configuration
      - {name: DQSMODE-replay_known, planner: DQSMODE, settings: {dqn_known: experienced}, maps: *ablation_maps, runs: 2}
      - {name: DQSMODE-held_chains, planner: DQSMODE, settings: {dqn_chain_store: once}, maps: *ablation_maps, runs: 2}
      - {name: DQSMODE-paper_memory, planner: DQSMODE, settings: {replay_memory: 20000, batch_size: 128}, maps: *ablation_maps, runs: 2}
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
