#!/bin/bash
# Generated with array.sbatch: the merge of the 16 shard folders into /work/main/results/conjecture,
# submitted by submit.sh with --dependency=afterok:ARRAY (runs once every task is done).
#SBATCH --job-name=vox-conjecture-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=320M
#SBATCH --time=2:00:00
#SBATCH --open-mode=append
#SBATCH --output=/work/main/experiments/slurm/conjecture/logs/merge-%j.out
set -eu
exec '/work/main/build/experiments/vox' conjecture '/work/main/experiments/configs/conjecture/canonical.yaml' --out '/work/main/results/conjecture' --merge \
    '/work/main/results/conjecture/shard-0-of-16' \
    '/work/main/results/conjecture/shard-1-of-16' \
    '/work/main/results/conjecture/shard-2-of-16' \
    '/work/main/results/conjecture/shard-3-of-16' \
    '/work/main/results/conjecture/shard-4-of-16' \
    '/work/main/results/conjecture/shard-5-of-16' \
    '/work/main/results/conjecture/shard-6-of-16' \
    '/work/main/results/conjecture/shard-7-of-16' \
    '/work/main/results/conjecture/shard-8-of-16' \
    '/work/main/results/conjecture/shard-9-of-16' \
    '/work/main/results/conjecture/shard-10-of-16' \
    '/work/main/results/conjecture/shard-11-of-16' \
    '/work/main/results/conjecture/shard-12-of-16' \
    '/work/main/results/conjecture/shard-13-of-16' \
    '/work/main/results/conjecture/shard-14-of-16' \
    '/work/main/results/conjecture/shard-15-of-16'
