# The paper experiment on a SLURM cluster, through the SLURM executor plugin
# (snakemake-executor-plugin-slurm, pinned in constraints.txt). Set your
# site's partition and account below (or in a second profile given after
# this one), then:
#   bash scripts/reproduce.sh paper --profile profiles/slurm
# or: snakemake --profile profiles/slurm --workflow-profile none --configfile config/paper.yaml
# Adapting it to a site (partition, account, limits, group size) and the
# measurements behind the figures: docs/pipeline.md, "Cluster".
executor: slurm
jobs: 200
keep-going: true
rerun-incomplete: true
latency-wait: 60
retries: 1
# The run jobs (2006 in the paper experiment) go to SLURM in groups of 8:
# one SLURM job of 8 cores and 8 x mem_mb runs 8 of them side by side
# (251 SLURM jobs instead of 2006).
groups:
  run_job: runs
group-components:
  runs: 8
default-resources:
  slurm_partition: "compute"
  slurm_account: ""
  runtime: 30
  mem_mb: 2000
  cpus_per_task: 1
set-resources:
  # per job: the longest measured ones (30 runs at the full budget) are
  # DWA over all 50 maps (about 13 CPU min), DQSMODE on M50 (about 11) and
  # CMAES on M50 (about 8); peak memory 0.65 GB (DQSMODE on M50)
  run_job:
    runtime: 60
    mem_mb: 2000
  stats:
    runtime: 60
    mem_mb: 8000
  figures:
    runtime: 120
    mem_mb: 8000
