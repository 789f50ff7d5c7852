#!/usr/bin/env bash
# A large velocity sweep as a Slurm job array: each array task runs one shard of the scene's
# velocities, then a dependent job merges the shard folders.
#
#   sbatch --array=1-16 assets/slurm/sweep.sbatch my_scene.toml results/
#   # when all tasks are done:
#   rfx merge results/shard_* --out results/merged
#
# Shard K of N takes velocity indices i with i % N == K - 1.
#SBATCH --job-name=rfx-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=rfx-%A_%a.log
set -euo pipefail
scene=${1:?scene file}
out=${2:?output folder}
k=${SLURM_ARRAY_TASK_ID:?run as a job array}
n=${SLURM_ARRAY_TASK_COUNT:?run as a job array}
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
rfx run "$scene" --out "$out/shard_$k" --shard "$k/$n"
