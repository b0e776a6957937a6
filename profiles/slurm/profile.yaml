# Snakemake profile for a SLURM cluster, through the official executor plugin
# (snakemake-executor-plugin-slurm 2.8.0: `pip install -c constraints.txt -e '.[cluster]'`).
#
#   snakemake --profile profiles/slurm                       # the paper
#   snakemake --profile profiles/slurm --configfile config/smoke.yaml
#
# Snakemake >= 9.19 reads `profile.yaml` here (`config.yaml` only as a fallback). The
# workflow profile profiles/default/ is applied on top of this one (per key), so keys set
# there (cores, printshellcmds, rerun-incomplete, ...) are not repeated here.
#
# Per rule, the plugin turns `threads:` into `sbatch --cpus-per-task`, `resources: mem_mb`
# into `--mem` (MB) and `resources: runtime` into `-t` (minutes); every rule of the workflow
# declares all three, the defaults below only cover rules that do not. The cheap jobs
# (tables, figures, animations, the report page: `localrules` in workflow/rules/common.smk)
# are not submitted: snakemake runs them on the submitting node.
#
# Site settings come from the environment, so this file needs no editing per cluster:
#   COVDER_SLURM_PARTITION  partition for every job (unset: the cluster's default partition)
#   COVDER_SLURM_ACCOUNT    account to charge (unset: the plugin guesses one, or submits
#                           without -A; its warning about guessing is harmless)
# tests/cluster/local-slurm.sh sets COVDER_SLURM_PARTITION=debug for its one-node cluster.
__use_yte__: true
__definitions__:
  - import os

executor: slurm

# Jobs queued in SLURM at once. The cluster's own scheduler starts a queued job the moment
# a CPU frees up, so queueing every ready job keeps the nodes busy between the plugin's
# status polls (the workflow has ~100 jobs, most of them seconds long).
jobs: 100

default-resources:
  mem_mb: 1000
  runtime: 30
  ?if os.environ.get("COVDER_SLURM_PARTITION"):
    slurm_partition: ?os.environ["COVDER_SLURM_PARTITION"]
  ?if os.environ.get("COVDER_SLURM_ACCOUNT"):
    slurm_account: ?os.environ["COVDER_SLURM_ACCOUNT"]

# No `groups:` on purpose. Every SLURM job costs two snakemake start-ups (~2 s CPU each:
# the batch script runs snakemake, which srun's snakemake again for the job) besides the
# polling delay, and grouping would save the sbatch and the polls, but plugin 2.8.0 runs
# the members of a group job one at a time (`--jobs 1` in its batch command) while
# holding all the CPUs of the group: measured slower on the smoke workflow (meshes group:
# 42 s for 13 one-second jobs, one CPU idle), and a group of the paper's bases would sit
# on one node. Bundle rules yourself with `--groups RULE=NAME --group-components NAME=N`
# if your cluster penalises many short jobs.

# Job status: squeue asks slurmctld, so it works without slurmdbd (sacct without accounting
# storage fails, and the plugin then stops tracking jobs: the run hangs with no error).
# squeue needs the cluster's MinJobAge >= 3 x the first-check delay below, or the plugin
# silently goes back to sacct; a finished job older than MinJobAge vanishes from squeue.
slurm-status-command: squeue
# Seconds before the first status check of a newly submitted job, and the interval the
# plugin returns to after any check that saw a job finish (default 40 s; a toy run with
# 40 s took 4x longer). While nothing finishes the plugin adds 10 s per check (hard-coded
# in 2.8.0, at most 180 s), so each level of the job graph costs ~11 s of waiting.
slurm-init-seconds-before-status-checks: 1
# Extra status queries inside one check when some job is not listed yet.
slurm-status-attempts: 5
# Wait for outputs to appear on a shared filesystem after a job ends (NFS caches).
latency-wait: 30
# SLURM job logs: .snakemake/slurm_logs/ (kept for failed jobs only).
