"""µs per trial of the numerical core (ask + CPG trajectory + tell), per CPG, no physics.

    python benchmarks/bench_learner.py [--trials N] [--set physics=mujoco]   (--set: the physics' config overrides)

`core_us_per_trial(cpg_name)` is what a physics benchmark calls to print the core's share of a trial.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run as a script from anywhere

from cpg_lab.config.compose import compose_config  # noqa: E402
from cpg_lab.cpg import CPGNetwork  # noqa: E402
from cpg_lab.learners import build_learner, input_code  # noqa: E402
from cpg_lab.records import DOF_SLOTS as SLOTS  # noqa: E402


def _network(cpg_name: str) -> CPGNetwork:
    return CPGNetwork.from_config(compose_config([f"cpg={cpg_name}"]).cpg, SLOTS)


def time_core(cpg_name: str, trials: int = 1000, steps: int = 300, dt: float = 0.01,
              seed: int = 0) -> dict[str, float]:
    """Mean µs per trial of ask, trajectory and tell (and their sum) over `trials` trials."""
    net = _network(cpg_name)
    learner = build_learner(compose_config().learner, net.n_outputs, 10, trials, seed)
    x = input_code(0.028, "sphere", 0.036)
    t_ask = t_traj = t_tell = 0.0
    clock = time.perf_counter
    for _ in range(trials):
        t0 = clock()
        y = learner.ask(x)
        t1 = clock()
        out = net.trajectory(y, steps=steps, dt=dt)
        t2 = clock()
        learner.tell(float(out[:, 0].mean()))
        t3 = clock()
        t_ask, t_traj, t_tell = t_ask + t1 - t0, t_traj + t2 - t1, t_tell + t3 - t2
    us = 1e6 / trials
    return {"ask": t_ask * us, "trajectory": t_traj * us, "tell": t_tell * us,
            "total": (t_ask + t_traj + t_tell) * us, "n_outputs": net.n_outputs}


def core_us_per_trial(cpg_name: str, trials: int = 1000) -> float:
    """µs per trial of ask + trajectory + tell for one CPG (S, M, C, H or any conf/cpg file)."""
    return time_core(cpg_name, trials)["total"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=1000)
    parser.add_argument("--cpgs", nargs="*", default=["S", "M", "C", "H"])
    parser.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                        help="config overrides of the physics trial (as run.py's), e.g. physics=mujoco")
    args = parser.parse_args()
    print(f"numerical core, µs per trial (mean of {args.trials} trials, 300 steps, no physics)")
    physics = {hand: physics_ms_per_trial(hand, overrides=args.set) for hand in ("icub", "dlr")}
    engine = compose_config(args.set).physics.engine
    print(f"a trial's physics: iCub {physics['icub']:.1f} ms, DLR {physics['dlr']:.1f} ms (run_trial on {engine})")
    print(f"{'cpg':<5}{'outputs':>8}{'ask':>9}{'trajectory':>12}{'tell':>9}{'total':>9}"
          f"{'/ iCub':>9}{'/ DLR':>8}")
    for name in args.cpgs:
        r = time_core(name, args.trials)
        print(f"{name:<5}{r['n_outputs']:>8d}{r['ask']:>9.1f}{r['trajectory']:>12.1f}"
              f"{r['tell']:>9.1f}{r['total']:>9.1f}{r['total'] / 1e3 / physics['icub']:>9.2%}"
              f"{r['total'] / 1e3 / physics['dlr']:>8.2%}")


def physics_ms_per_trial(hand: str, trials: int = 10, overrides=()) -> float:
    """ms of run_trial on a CPG-like trajectory (the denominator of the core's share), on the engine
    `overrides` choose (physics=NAME; PyBullet by default)."""
    from bench_physics import trajectories
    from cpg_lab.sim.engines import make_simulation
    sim = make_simulation(compose_config([f"hand={hand}", *overrides]))
    q_des = [sim.hand.out_to_q_des(o) for o in trajectories(trials, sim.steps)]
    t0 = time.perf_counter()
    for q in q_des:
        sim.run_trial(q)
    sim.close()
    return (time.perf_counter() - t0) / trials * 1e3


if __name__ == "__main__":
    main()
