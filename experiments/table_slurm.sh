#!/usr/bin/env bash
# The paper table (experiments/table.json) on several nodes of a Slurm cluster, over MPI (README,
# "Running over MPI"): one rank per task, each on its task's cores with OpenMP. Submit from the
# repository (built with AGGLOFIT_MPI on, on a file system every node sees):
#   sbatch experiments/table_slurm.sh
# The sweep's 42 points (6 variants and a 6 x 6 grid, one run each) go in rounds of one point per
# rank: 8 ranks take ceil(42 / 8) = 6 rounds instead of 42. The PS fit that follows runs its single
# tablet per evaluation on one rank (and a Jacobian's two points on two): the other ranks wait, and
# rank 0 says so. Rank 0 writes out/table and the tablet cache; the other ranks write nothing outside
# their scratch folders in $TMPDIR.
#SBATCH --job-name=agglofit-table
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=2
#SBATCH --cpus-per-task=16
#SBATCH --time=06:00:00
#SBATCH --output=agglofit-table-%j.log
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-$(dirname "$0")/..}"
export OMP_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}" OMP_PLACES=cores OMP_PROC_BIND=close
# srun starts the ranks when Slurm has Open MPI's PMIx plugin (srun --mpi=list shows pmix); otherwise
# replace the line by: mpirun -n "$SLURM_NTASKS" --map-by "ppr:${SLURM_NTASKS_PER_NODE}:node:pe=${SLURM_CPUS_PER_TASK}" ...
srun --mpi=pmix --cpu-bind=cores ./build/app/agglofit table experiments/table.json --out out/table --cache out/tablets
