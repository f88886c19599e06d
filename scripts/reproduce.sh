#!/usr/bin/env bash
# Install (if needed) and run an experiment end to end: runs, statistics,
# tables, figures and the HTML report.
#   bash scripts/reproduce.sh            # the quick reproduction (default)
#   bash scripts/reproduce.sh full       # the full budget, 3 runs, no sensitivity/warm-start study
#   bash scripts/reproduce.sh paper      # the full paper experiment
#   bash scripts/reproduce.sh smoke      # the CI smoke run
# Extra arguments go to snakemake (e.g. --cores 8, --profile profiles/slurm).
set -euo pipefail
cd "$(dirname "$0")/.."
exp=${1:-quick}
[ $# -gt 0 ] && shift
[ -f "config/$exp.yaml" ] || { echo "error: no experiment config/$exp.yaml (have: $(ls config/*.yaml | xargs -n1 basename | sed 's/.yaml//' | tr '\n' ' '))" >&2; exit 2; }
bash scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
# what is about to run: jobs, runs (those already recorded count as done) and the expected time
# from the per-run times measured on this machine (rp2b/data/run_times.csv)
cores=$(nproc)
for ((i = 1; i <= $#; i++)); do
  case ${!i} in
    --cores|-c) j=$((i + 1)); cores=${!j} ;;
    --cores=*) cores=${!i#--cores=} ;;
  esac
done
[[ $cores =~ ^[0-9]+$ ]] || cores=$(nproc)
echo "experiment $exp:"
python -m rp2b estimate "config/$exp.yaml" --cores "$cores" | sed 's/^/  /' || true
start=$(date +%s)
# profiles/default, unless another profile is given: then that profile alone
# (snakemake would otherwise also load profiles/default as the workflow
# profile, whose default-resources replace the other profile's whole)
profile=(--profile profiles/default)
for a in "$@"; do case $a in --profile|--profile=*) profile=(--workflow-profile none) ;; esac; done
snakemake "${profile[@]}" --configfile "config/$exp.yaml" "$@"
echo "experiment $exp finished in $(( $(date +%s) - start )) s; report: results/$exp/report.html"
