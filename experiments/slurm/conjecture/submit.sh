#!/bin/sh
# Submit the shards of conjecture as a job array, then their merge after them.
set -eu
cd "$(dirname "$0")"
mkdir -p logs  # sbatch --output needs the folder
array=$(sbatch --parsable array.sbatch)
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$array" merge.sbatch)
merge=${merge%%;*}
echo "array $array"
echo "merge $merge"
