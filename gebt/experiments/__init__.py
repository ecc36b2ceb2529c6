"""Experiments: the paper's protocol into a run folder, batches of runs, and the cost
studies (scaling, profiling)."""
