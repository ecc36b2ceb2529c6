"""``python -m gebt.experiments.job JOB_FILE FAULT_LOG``: one batch job in a fresh process (the
Dask path's worker side; see :func:`gebt.experiments.batch.run_job_process`)."""

import pickle
import sys


def main(argv=None):
    from gebt.experiments.batch import run_child

    job_file, log = (argv or sys.argv[1:])[:2]
    with open(job_file, "rb") as fh:
        job = pickle.load(fh)
    run_child(job, None, log)
    return 0


if __name__ == "__main__":
    sys.exit(main())
