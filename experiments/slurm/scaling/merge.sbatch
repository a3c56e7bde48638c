#!/bin/bash
# Generated with array.sbatch: the merge of the 4 shard folders into /work/main/results/scaling,
# submitted by submit.sh with --dependency=afterok:ARRAY (runs once every task is done).
#SBATCH --job-name=vox-scaling-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1344M
#SBATCH --time=0:30:00
#SBATCH --open-mode=append
#SBATCH --output=/work/main/experiments/slurm/scaling/logs/merge-%j.out
set -eu
exec '/work/main/build/experiments/vox' merge '/work/main/results/scaling' \
    '/work/main/results/scaling/shard-0-of-4' \
    '/work/main/results/scaling/shard-1-of-4' \
    '/work/main/results/scaling/shard-2-of-4' \
    '/work/main/results/scaling/shard-3-of-4'
