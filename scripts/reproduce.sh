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
start=$(date +%s)
snakemake --profile profiles/default --configfile "config/$exp.yaml" "$@"
echo "experiment $exp finished in $(( $(date +%s) - start )) s; report: results/$exp/report.html"
