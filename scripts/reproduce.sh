#!/usr/bin/env bash
# Install (if needed) and run an experiment end to end: runs, statistics,
# tables, figures and the HTML report.
#   bash scripts/reproduce.sh            # the quick reproduction (default)
#   bash scripts/reproduce.sh full       # the full budget, 3 runs, no sensitivity/warm-start study
#   bash scripts/reproduce.sh paper      # the full paper experiment
#   bash scripts/reproduce.sh smoke      # the CI smoke run
#   bash scripts/reproduce.sh paper --only NAME[,NAME]
#                                        # the named planners at the paper's scale, every other
#                                        # planner's runs taken from the archive (archive/paper;
#                                        # --archive DIR for another); results in results/paper-archived
#   bash scripts/reproduce.sh paper --only NAME --any-cpu
#                                        # the same on another kind of CPU than the archive's: its
#                                        # runs are then that CPU's, not what this one would give
# Extra arguments go to snakemake (e.g. --cores 8, --profile profiles/slurm).
set -euo pipefail
cd "$(dirname "$0")/.."
exp=${1:-quick}
[ $# -gt 0 ] && shift
[ -f "config/$exp.yaml" ] || { echo "error: no experiment config/$exp.yaml (have: $(ls config/*.yaml | xargs -n1 basename | sed 's/.yaml//' | tr '\n' ' '))" >&2; exit 2; }
only=""
archive=""
any_cpu=0
rest=()
while [ $# -gt 0 ]; do
  case $1 in
    --only) only=${2:?--only needs NAME[,NAME]}; shift 2 ;;
    --only=*) only=${1#--only=}; shift ;;
    --archive) archive=${2:?--archive needs a folder}; shift 2 ;;
    --archive=*) archive=${1#--archive=}; shift ;;
    --any-cpu) any_cpu=1; shift ;;
    *) rest+=("$1"); shift ;;
  esac
done
set -- "${rest[@]+"${rest[@]}"}"
bash scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
config="config/$exp.yaml"
if [ "$any_cpu" = 1 ] && [ -z "$only" ] && [ -z "$archive" ]; then
  echo "error: --any-cpu applies to runs taken from an archive: give --only NAME[,NAME] or --archive DIR" >&2; exit 2
fi
if [ -n "$only" ] || [ -n "$archive" ]; then
  # the experiment with its runs taken from the archive where they match (docs/adding_a_baseline.md)
  archive=${archive:-archive/$exp}
  [ -f "$archive/manifest.json" ] || { echo "error: $archive/manifest.json: no archive there (make one with python -m rp2b archive make, docs/architecture.md)" >&2; exit 2; }
  config="results/$exp-archived.yaml"
  mkdir -p results
  python - "config/$exp.yaml" "$config" "$exp-archived" "$archive" "$only" "$any_cpu" <<'PY'
import sys
from pathlib import Path

import yaml

src, dst, name, archive, only, any_cpu = sys.argv[1:]
cfg = yaml.safe_load(Path(src).read_text())
cfg["experiment"] = name
cfg["description"] = f"{cfg.get('description', src)}; runs from {archive} where they match"
if cfg.get("maps_file"):
    cfg["maps_file"] = str(Path(cfg["maps_file"]).resolve())
cfg["reference_archive"] = {"path": str(Path(archive).resolve())}
if only:
    cfg["reference_archive"]["only"] = [n.strip() for n in only.split(",") if n.strip()]
if any_cpu == "1":
    cfg["reference_archive"]["any_cpu"] = True
Path(dst).write_text(f"# made by scripts/reproduce.sh from {src}\n" + yaml.safe_dump(cfg, sort_keys=False))
PY
  exp="$exp-archived"
fi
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
python -m rp2b estimate "$config" --cores "$cores" | sed 's/^/  /' || true
start=$(date +%s)
# profiles/default, unless another profile is given: then that profile alone
# (snakemake would otherwise also load profiles/default as the workflow
# profile, whose default-resources replace the other profile's whole)
profile=(--profile profiles/default)
for a in "$@"; do case $a in --profile|--profile=*) profile=(--workflow-profile none) ;; esac; done
snakemake "${profile[@]}" --configfile "$config" "$@"
echo "experiment $exp finished in $(( $(date +%s) - start )) s; report: results/$exp/report.html"
