# Where runs go: outputs/ under the folder run.py was started from (${cwd:} is a resolver of run.py's).
root_dir: ${cwd:}
output_dir: ${paths.root_dir}/outputs
