# Run and sweep folders are named by the command's overrides, not the clock: the same command
# finds its own folders again (that is how a sweep resumes), different commands never share one.
run:
  dir: ${paths.output_dir}/runs/${experiment_name}/${run_id:${hydra:job.override_dirname}}
sweep:
  dir: ${paths.output_dir}/multirun/${experiment_name}
  subdir: ${run_id:${hydra:job.override_dirname}}
job:
  chdir: false
  config:
    override_dirname:
      kv_sep: "="
      item_sep: ","
      exclude_keys: [experiment, experiment_name, overwrite, progress, log_every, hydra.launcher.n_jobs, paths.output_dir,
                     logger, logger.tensorboard.every, logger.tensorboard.flush_secs, logger.mlflow.tracking_uri,
                     logger.mlflow.experiment, logger.mlflow.every, logger.mlflow.artifacts, logger.mlflow.timeout_s]
job_logging:
  handlers:
    file:
      filename: ${hydra:runtime.output_dir}/run.log
callbacks:
  check_output_dir:
    _target_: cpg_lab.app.callbacks.CheckOutputDir
  check_loggers:
    _target_: cpg_lab.app.callbacks.CheckLoggers
