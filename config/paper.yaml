# One-command reproduction of the paper: all 50 maps, every registered
# planner, 30 runs, the full budget; the P_rl sensitivity study (20
# configurations x 50 maps x 8 runs of DQSMODE, Section 6.1), the Page test
# data (DQSMODE and MODE traces, Section 6.2) and the warm-start runs.
experiment: paper
description: all 50 maps, every planner, 30 runs, full MaxFEs, sensitivity, Page test, warm start
planners: all
# every planner registered for the main study (`python -m rp2b planners`: studies)
maps: all
runs: 30
base_seed: 2025
budget_scale: 1.0
# one job per (planner, 10 maps) looping over its 30 runs: about 330 job processes, whose start-up
# (0.9 s each) is under 2 % of the work, and a job takes at most a few minutes, so the last jobs do
# not leave a core idle for long; the classical planners take milliseconds to seconds per run, so
# their jobs cover all 50 maps
maps_per_job: {default: 10, classical: 50}
studies:
  # (the cell at DQSMODE's defaults, 0.5 -> 0, is the main study's runs 0-7, taken from its jobs)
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
    maps: all
    runs: 5
    maps_per_job: 10
  # the rl study is ours, not the paper's (studies/study_rl.md): the five configurations on all 50 maps x 3
  # runs; each single-setting ablation on 16 maps x 2 runs (the first 2 seeds of the same maps), enough
  # for a Holm-corrected Wilcoxon test over 18 comparisons to detect an effect of one sign on about
  # 13 of the 16 maps (on 8 maps no p-value could pass Holm's threshold). docs/paper_run.md: its cost.
  # the paper-like readings of docs/fidelity.md in their planners' places (the report's paper-like tau)
  fidelity:
    enabled: true
  rl:
    enabled: true
    maps: all
    runs: 3
    maps_per_job: 10
    reference: MODE
    figure_maps: [M3, M8, M16, M22, M30, M37, M40, M49]
    # the configurations of the defaults (rp2b/data/experiment_defaults.yaml), on common seeds; the
    # single-setting ablations on 16 maps x 2 runs (the first 2 seeds of the same maps)
    ablations:
      maps: [M3, M8, M11, M14, M16, M19, M22, M24, M27, M30, M33, M37, M40, M45, M49, M50]
      runs: 2
# suites and report: the defaults (rp2b/data/experiment_defaults.yaml)
