# An MLflow run per job, in the experiment named by experiment_name: the job's overrides as parameters
# and tags, a point every log_every trials, result.json's figures at the end. By default a folder
# store, mlruns/ beside outputs/ (logger.mlflow.tracking_uri=http://HOST:5000 for a server).
# Keys and defaults: MlflowLoggerConfig in cpg_lab/config/schema.py.
mlflow: {}
