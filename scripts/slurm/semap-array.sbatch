#!/usr/bin/env bash
# One `semap map` run per task of a Slurm job array: task K runs run K of the
# manifest (semap batch MANIFEST --only K), with its output in the task's log.
#
#   n=$(semap batch runs.txt --print-commands | wc -l)
#   sbatch --array=1-$n scripts/slurm/semap-array.sbatch runs.txt
#   semap batch runs.txt --collect --summary results.csv     # when every task has ended
#
# Relative paths in the manifest are relative to the manifest; sbatch runs the
# task in the directory it was submitted from. SEMAP=PATH: the semap binary
# (default: semap on PATH). Cores per task: give sbatch --cpus-per-task.
#SBATCH --job-name=semap-map
#SBATCH --cpus-per-task=2
#SBATCH --output=semap-map-%A_%a.log
set -euo pipefail
manifest=${1:?usage: sbatch --array=1-N semap-array.sbatch MANIFEST}
task=${SLURM_ARRAY_TASK_ID:?not a job-array task: submit with sbatch --array=1-N}
exec "${SEMAP:-semap}" batch "$manifest" --only "$task" --quiet
