"""Learners from outside the paper on our environments (docs/baselines.md): the deep-RL baseline that
sets joint targets directly. Needs the `[baselines]` extra (stable-baselines3, with torch)."""
