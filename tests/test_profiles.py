"""The Snakemake profiles as the pinned Snakemake reads them.

The SLURM profile is run against a real SLURM by scripts/test_slurm_profile.sh
(.ci/run); these tests check what the command line makes of it.
"""
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]

snakemake_cli = pytest.importorskip("snakemake.cli")


def parsed(monkeypatch, *argv):
    monkeypatch.chdir(ROOT)
    _, args = snakemake_cli.parse_args(list(argv) + ["-n"])
    return args


def test_slurm_profile_alone_keeps_its_resources_and_groups(monkeypatch):
    args = parsed(monkeypatch, "--profile", "profiles/slurm", "--workflow-profile", "none")
    assert args.executor == "slurm"
    for name in ("slurm_partition", "slurm_account", "runtime", "mem_mb", "cpus_per_task"):
        assert name in args.default_resources
    assert args.groups == {"run_job": "runs"}
    assert args.group_components == {"runs": 8}
    run_job = args.set_resources["run_job"]
    assert run_job["runtime"].value == 60 and run_job["mem_mb"].value == 2000
    assert args.cores is None  # a group asks for as many cores as it has jobs


def test_default_workflow_profile_would_replace_the_slurm_resources(monkeypatch):
    # why reproduce.sh and docs/pipeline.md pass --workflow-profile none
    args = parsed(monkeypatch, "--profile", "profiles/slurm")
    assert "slurm_partition" not in args.default_resources


def test_site_profile_after_the_slurm_profile_sets_partition_account_cores(monkeypatch, tmp_path):
    profile = yaml.safe_load((ROOT / "profiles/slurm/config.yaml").read_text())
    resources = dict(profile["default-resources"], slurm_partition="site", slurm_account="acct")
    site = tmp_path / "site"
    site.mkdir()
    (site / "config.yaml").write_text(yaml.safe_dump({"default-resources": resources, "cores": 2}))
    args = parsed(monkeypatch, "--profile", "profiles/slurm", "--profile", str(site), "--workflow-profile", "none")
    assert set(args.default_resources) >= {"slurm_partition", "slurm_account", "runtime", "mem_mb"}
    assert args.cores == 2
    assert args.groups == {"run_job": "runs"}
