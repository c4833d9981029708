"""Learners that propose CPG parameters from the object's code (ask) and learn from a reward (tell)."""
from cpg_lab.learners.base import Learner, build_learner
from cpg_lab.learners.input_code import input_code

__all__ = ["Learner", "build_learner", "input_code"]
