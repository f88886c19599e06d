# RP2B-24 benchmark: every planner on every map and seed, then the
# statistics, the tables and figures, and the report (Reda et al. 2025).
# Experiments: config/quick.yaml (without --configfile), config/smoke.yaml, config/full.yaml,
# config/paper.yaml; choose one with --configfile. Keys an experiment leaves out take the values of
# rp2b/data/experiment_defaults.yaml, never another experiment's. See README.md and config/README.md.
from snakemake.utils import min_version

min_version("9.0")


if not config:  # no --configfile (nor --config): the quick reproduction

    configfile: "config/quick.yaml"



report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/run.smk"
include: "workflow/rules/aggregate.smk"
include: "workflow/rules/stats.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/plots.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        all_targets(),
    default_target: True
