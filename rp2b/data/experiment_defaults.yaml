# The value of every key an experiment's config may leave out, and nothing else.
# rp2b.pipeline.resolve lays the config over this file: a mapping merges key by key, any other
# value (a list, a number, 'all') replaces the default, and null removes a key (a suite, say).
# The keys themselves are described in workflow/schemas/config.schema.yaml and config/README.md.
description: ""
planners: all                 # every planner registered for the main study (python -m rp2b planners)
maps: all
base_seed: 0
maps_per_job: 1
plugins: []
cost: {spline_points: 100, beta: 100, violation_mode: sum, charge_reward_queries: false}
planner_settings: {}
studies:
  # the paper's P_rl sensitivity study (Section 6.1): DQSMODE on a grid of (p_rl_init, p_rl_min)
  sensitivity:
    enabled: false
    planner: DQSMODE
    maps: all
    runs: 8
    maps_per_job: 10
    p_rl_init: [0.1, 0.3, 0.5, 0.7, 0.9]
    p_rl_min: [0.0, 0.01, 0.05, 0.1]
  # the paper's warm start (Section 6.2): a run that loads the model its cold run saved
  warm_start:
    enabled: false
    planner: [QSMODE, DQSMODE]   # the Q-table's and the network's warm start (Section 6.2)
    maps: all
    runs: 5
    maps_per_job: 10
  # what the RL part adds (studies/study_rl.md): registered configurations on common seeds; the
  # single-setting ablations (planners/rl_ablations.py) may run on fewer maps and runs (ablations)
  rl:
    enabled: false
    maps: all
    runs: 3
    maps_per_job: 10
    reference: MODE
    figure_maps: []
    configurations: [MODE, QSMODE-literal, QSMODE, DQSMODE-literal, DQSMODE,
                     literal+cells, literal+pessimistic, literal+backward, literal+no_revisit, literal+reward_table,
                     QSMODE-cells, QSMODE-pessimistic, QSMODE-backward, QSMODE-no_revisit, QSMODE-reward_table,
                     QSMODE+prefix_chains,
                     DQSMODE-replay_known, DQSMODE-held_chains, DQSMODE-paper_memory]
    ablations: {}             # {maps: ..., runs: ...} of the ablations; default: the study's
  # the fidelity readings (docs/fidelity.md, baselines/metaheuristics/readings.py) on the main
  # study's maps and seeds, each in its planner's place in the suite's ranking, and together
  fidelity:
    enabled: false
    suite: [metaheuristics, classical]   # each suite takes the readings of its planners
    readings: paper-like
# the comparisons of the paper's tables (docs/statistics.md); each suite also takes every planner
# of its families that runs in the main study (a new baseline appears without editing a config)
suites:
  metaheuristics:
    algorithms: [GA, DE, SA, PSO, ABC, CSO, CSOA, FA, BAS, TLBO, GWO, MFO, WOA, HHO, CMAES, IMODEII, QSMODE, DQSMODE]
    families: [metaheuristic]
    reference: DQSMODE
    paper_table: table2
  classical:
    algorithms: [A*, Dijkstra, RRT, RRT*, APF, DWA, QSMODE, DQSMODE]
    families: [classical]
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
