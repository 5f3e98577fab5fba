#!/usr/bin/env bash
# One shard of a qnav evaluation per task of a Slurm job array (docs/evaluation_at_scale.md).
# Submit from the repository root (the tasks run in the submit folder):
#
#   sbatch --array=1-8 scripts/slurm_eval.sh configs/default.yaml [key.path=value ...]
#   sbatch --dependency=afterok:<job id> --wrap \
#     'build/release/bin/qnav merge results/default results/default/shard_*_of_8'
#
# Task K of an array of N evaluates every N-th episode from the K-th (qnav eval --shard K/N) into
# results/<config name>/shard_K_of_N, with one worker process per CPU of the task. A task cut
# short (time limit, preemption, a crashed worker) resumes where it stopped when it runs again;
# to rerun task 3 of 8 alone, name the shard count: QNAV_SHARDS=8 sbatch --array=3 ...
# Environment: QNAV (the qnav binary, default build/release/bin/qnav), QNAV_OUT (the results
# folder, default results/<config name>), QNAV_SHARDS (N, default the array's task count).
#
# Adjust to the cluster (partition, account, memory: one pipeline per worker process):
#SBATCH --job-name=qnav-eval
#SBATCH --cpus-per-task=4
#SBATCH --mem=16G
#SBATCH --time=12:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

if [ $# -lt 1 ]; then
  echo "usage: sbatch --array=1-N $0 CONFIG [key.path=value ...]" >&2
  exit 2
fi
config=$1
shift
task=${SLURM_ARRAY_TASK_ID:-}
shards=${QNAV_SHARDS:-${SLURM_ARRAY_TASK_COUNT:-}}
if [ -z "$task" ] || [ -z "$shards" ]; then
  echo "$0: not a task of a Slurm job array (submit with sbatch --array=1-N)" >&2
  exit 2
fi
qnav=${QNAV:-build/release/bin/qnav}
out=${QNAV_OUT:-results/$(basename "$config" .yaml)}
workers=${SLURM_CPUS_PER_TASK:-1}

# Overrides after the script's own: a user's eval.workers=... wins.
cmd=("$qnav" eval "$config" --out "$out" --shard "$task/$shards" "eval.workers=$workers" "$@")
echo "slurm_eval: task $task of $shards on $(hostname): ${cmd[*]}"
exec "${cmd[@]}"
