# No logger (the default): a run shows itself through its progress bar or run.log, and trials.parquet.
