"""The speed benchmarks (benchmarks, not tests): ``python -m rp2b bench --suite SUITE`` or
``python -m benchmarks SUITE``. One module per suite, each with a ``main(argv)``:

- ``cost``: evaluations per second of the batch evaluator against a vectorised NumPy cost;
- ``evaluate``: ``python -m rp2b evaluate`` end to end against the kernel;
- ``rl``: QSMODE's and DQSMODE's wall time against MODE's;
- ``metaheuristics``: each metaheuristic's own work against the time spent scoring its population;
- ``classical``: the six classical planners' time per map;
- ``per_evaluation``: whole runs' time per evaluation over all 50 maps (CMAES against CMAES-cma);
- ``compiled_share``: the compiled kernels' share of whole runs, the bound on what fusing the
  Python layer could gain.

Each prints ratios against a baseline measured in the same run.
"""

#: The suites, by name (the module of each).
SUITES = ("cost", "evaluate", "rl", "metaheuristics", "classical", "per_evaluation", "compiled_share")
