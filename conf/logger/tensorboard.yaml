# TensorBoard event files in the run folder, a point per trial under trials.parquet's column names:
# `tensorboard --logdir outputs/multirun/NAME` overlays a sweep's runs, named by their folders.
# Keys and defaults: TensorBoardLoggerConfig in cpg_lab/config/schema.py.
tensorboard: {}
