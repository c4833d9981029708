"""The engines behind one protocol (engine.py) and the trial runner above them (simulation.py): what
turns a trial's q_des into its sensed record. The model they build lives in cpg_lab/model/."""
