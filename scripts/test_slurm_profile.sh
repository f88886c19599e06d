#!/usr/bin/env bash
# Test of profiles/slurm against a real SLURM: the smoke experiment
# (config/smoke.yaml) through `--profile profiles/slurm` on the one-node
# cluster of scripts/slurm_local.sh, compared byte for byte with the local
# smoke run (results/smoke, made or brought up to date by
# scripts/reproduce.sh smoke): every file under stats/ and tables/.
#
#   bash scripts/test_slurm_profile.sh            # start the cluster, run, compare, stop the cluster
#   RP2B_SLURM_KEEP=1 bash scripts/test_slurm_profile.sh   # leave the cluster running afterwards
#
# The committed profile is used as it is; this cluster's partition and
# account, its node's core count as the limit of a group job (`cores`) and a
# first status check after 5 s instead of 40 come from a second profile
# written to the work directory (a copy of the
# profile's default-resources with slurm_partition and slurm_account
# replaced: Snakemake replaces a key of an earlier profile as a whole). The
# SLURM run works in results/slurm-test/ (its results in
# results/slurm-test/results/smoke). Also checks that a second start on the
# same ports fails in one line. Prints the wall time of both runs and ends
# with "N passed, N failed".
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$PWD
PARTITION=${RP2B_SLURM_PARTITION:-rp2b}
ACCOUNT=${RP2B_SLURM_ACCOUNT:-rp2b}
WORK=$REPO/results/slurm-test

fail() { echo "test_slurm_profile: FAILED: $*" >&2; echo "0 passed, 1 failed"; exit 1; }

bash scripts/setup.sh
export PATH="$REPO/.venv/bin:$PATH"
export OMP_NUM_THREADS=1

# 1. the local run (a no-op when results/smoke is up to date)
mkdir -p "$REPO/results"
t0=$(date +%s)
bash scripts/reproduce.sh smoke > "$REPO/results/smoke-local.log" 2>&1 \
    || fail "the local smoke run failed (see results/smoke-local.log)"
local_s=$(( $(date +%s) - t0 ))

# 2. the cluster
out=$(bash scripts/slurm_local.sh start 2>&1) || {
    [ "${RP2B_SLURM_KEEP:-0}" = 1 ] || bash scripts/slurm_local.sh stop > /dev/null 2>&1 || true
    fail "$(echo "$out" | grep 'cannot start' | tail -n 1)"
}
echo "$out"
eval "$(bash scripts/slurm_local.sh env)"
[ "${RP2B_SLURM_KEEP:-0}" = 1 ] || trap 'bash scripts/slurm_local.sh stop > /dev/null 2>&1 || true' EXIT

passed=0 failed=0

# 2b. a failure to start is one clear line: a second cluster on the same ports
second=/tmp/rp2b-slurm-second-$$
err=$(RP2B_SLURM_DIR=$second bash scripts/slurm_local.sh start 2>&1 > /dev/null) && rc=0 || rc=$?
RP2B_SLURM_DIR=$second bash scripts/slurm_local.sh stop > /dev/null 2>&1 || true
if [ "$rc" = 1 ] && [ "$(printf '%s\n' "$err" | wc -l)" = 1 ] && [[ $err == "slurm_local: cannot start: port "*" in use"* ]]; then
    echo "test_slurm_profile: a second start on the same ports fails in one line: $err"
    passed=$((passed + 1))
else
    echo "test_slurm_profile: a second start on the same ports should fail in one line; rc $rc, said: $err" >&2
    failed=$((failed + 1))
fi

# 3. the smoke experiment through SLURM, from scratch, in its own directory.
# The site profile: this cluster's partition and account, its node's core
# count as the limit of a group job (see docs/pipeline.md, "Cluster"), and
# status checks 5 s apart.
rm -rf "$WORK"
mkdir -p "$WORK/site-profile"
node_cpus=$(sinfo -h -p "$PARTITION" -o %c | head -n 1)
python - "$REPO/profiles/slurm/config.yaml" "$WORK/site-profile/config.yaml" "$PARTITION" "$ACCOUNT" "$node_cpus" <<'EOF'
import sys, yaml
src, dst, partition, account, node_cpus = sys.argv[1:]
with open(src) as f:
    profile = yaml.safe_load(f)
resources = dict(profile.get("default-resources") or {})
resources["slurm_partition"] = partition
resources["slurm_account"] = account
with open(dst, "w") as f:
    # a one-node test cluster answers status queries at once: check every 5 s instead of the
    # plugin's 40 s and more, which the six steps after the run jobs would each wait for
    yaml.safe_dump({"default-resources": resources, "cores": int(node_cpus),
                    "slurm-init-seconds-before-status-checks": 5}, f, sort_keys=False)
EOF
since=$(date +%Y-%m-%dT%H:%M:%S)
t0=$(date +%s)
snakemake --snakefile "$REPO/Snakefile" --directory "$WORK" --configfile "$REPO/config/smoke.yaml" \
    --profile "$REPO/profiles/slurm" --profile "$WORK/site-profile" --workflow-profile none \
    > "$WORK/snakemake.log" 2>&1 || fail "the smoke run through SLURM failed: $(grep -m1 -iE 'error|exception' "$WORK/snakemake.log" || tail -n 1 "$WORK/snakemake.log") (see $WORK/snakemake.log)"
slurm_s=$(( $(date +%s) - t0 ))

# 4. every job went through SLURM, and finished there
jobs_total=$(sacct -X -n -P -S "$since" -o JobID | wc -l)
jobs_done=$(sacct -X -n -P -S "$since" -o State | grep -c '^COMPLETED$' || true)
[ "$jobs_total" -gt 0 ] || fail "sacct shows no job of the SLURM run"
[ "$jobs_done" = "$jobs_total" ] || fail "sacct: $jobs_done of $jobs_total jobs COMPLETED: $(sacct -X -n -P -S "$since" -o JobID,JobName,State | grep -v COMPLETED | head -n 3 | tr '\n' ' ')"

# 5. byte for byte
for d in stats tables; do
    a=$REPO/results/smoke/$d b=$WORK/results/smoke/$d
    [ -d "$a" ] || fail "no local $a"
    [ -d "$b" ] || fail "no SLURM $b"
    if diff <(cd "$a" && find . -type f | sort) <(cd "$b" && find . -type f | sort) > /dev/null; then
        passed=$((passed + 1))
    else
        echo "test_slurm_profile: $d: different file lists:" >&2
        diff <(cd "$a" && find . -type f | sort) <(cd "$b" && find . -type f | sort) | head -n 10 >&2 || true
        failed=$((failed + 1))
    fi
    while IFS= read -r f; do
        if cmp -s "$a/$f" "$b/$f"; then passed=$((passed + 1)); else echo "test_slurm_profile: differs: $d/$f" >&2; failed=$((failed + 1)); fi
    done < <(cd "$a" && find . -type f | sort)
done
echo "test_slurm_profile: $jobs_total SLURM jobs, all COMPLETED (sacct); wall time: SLURM run ${slurm_s} s, local run ${local_s} s"
echo "test_slurm_profile: stats/ and tables/ compared file by file"
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
