#!/bin/bash
# A Slurm job array that trains one spec's grid with a Python learner (feedfreq.Study), in
# shards: each array task trains every N-th run of the grid (N = the array's size) into the
# shared results folder, and the task that finds the grid complete analyses it.
#
#   pip install ./crates/py               # once, into the environment the tasks use
#   sbatch --array=0-63 docs/slurm/python-array.sh experiments/table3.toml \
#       --learner examples/python/numpy_cacla.py:make_agent
#   # after the array, if no task analysed (one failed): the analysis, nothing retrains
#   python -m feedfreq reproduce experiments/table3.toml --learner examples/python/numpy_cacla.py:make_agent
#
# Arguments after the spec go to `python -m feedfreq reproduce` (e.g. `--scale quick`,
# `--results DIR`). A killed task loses only the runs it had not finished: resubmit the array
# and each shard trains what is missing. Set PYTHON to the interpreter of that environment.
#SBATCH --job-name=feedfreq-py
#SBATCH --array=0-63
#SBATCH --cpus-per-task=4
#SBATCH --time=24:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:?submit with sbatch from the workspace root}"
exec "${PYTHON:-python3}" -m feedfreq reproduce "$@" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "${SLURM_ARRAY_TASK_ID:?run as a job array}/${SLURM_ARRAY_TASK_COUNT}"
