"""A CPG declared as data (conf/cpg/*.yaml): experts of coupled oscillators, optionally gated.

One schema serves every CPG (CpgConfig in cpg_lab/config/schema.py, docs/cpg_and_learner.md):

    name: C
    selector: false            # true: a selector gates the experts' outs (Eqs 4-5)
    shared_frequency: null     # null: each expert has its own ν; an expert's name: its ν drives all
    initial_phase: zero        # zero | locked (phases start at the desired offsets)
    constants: {a: 20.0, b: 20.0, w: 1.0}
    ranges: {nu: [0, 6], R: [0, 1], C: [0, 2], phi: [-3, 3]}   # Appendix 7.2
    experts:
      C:
        nu: ...                # optional: [lo, hi] (learned) or a number (fixed); default ranges.nu
        oscillators:
          N1: {drives: [FE_I]} # optional R:, C: as for nu
        couplings:
          - {between: [N1, N2]}   # optional phi: as for nu, w: a number (default constants.w)

The learner's outputs y ∈ [0, 1] map linearly onto the learned parameters' ranges, in the order of
`output_names`: per expert ν, R*, C*, φ*, then (selector) one gate per expert.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from omegaconf import OmegaConf

from cpg_lab import exact
from cpg_lab.config.schema import typed_cpg
from cpg_lab.cpg import oscillator as osc

_RANGE_KINDS = ("nu", "R", "C", "phi")


def _fail(key: str, message: str) -> None:
    raise ValueError(f"{key}: {message}")


def _range(value: Any, key: str) -> tuple[float, float]:
    if not (isinstance(value, (list, tuple)) and len(value) == 2):
        _fail(key, f"expected a range [min, max], got {value!r}")
    lo, hi = float(value[0]), float(value[1])
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo >= hi:
        _fail(key, f"range [{lo}, {hi}] needs finite min < max; fix the range")
    return lo, hi


def _suffix(osc_name: str) -> str:
    """'N3' → '3' (the paper's R3, C3, φ13); any other name → '_name'."""
    return osc_name[1:] if re.fullmatch(r"N\d+", osc_name) else f"_{osc_name}"


@dataclass(frozen=True)
class _Source:
    """Where a physical value comes from: a learned output (index) or a fixed number."""
    index: int | None
    fixed: float = 0.0


class CPGNetwork:
    """A CPG (S, M, C, H or any other declared in YAML) mapping learner outputs to out (steps, slots)."""

    def __init__(self) -> None:  # use from_config
        self.name: str = ""
        self.slots: tuple[str, ...] = ()
        self.expert_names: tuple[str, ...] = ()
        self.selector: bool = False
        self.output_names: tuple[str, ...] = ()
        self.initial_phase: str = "zero"
        self.a = self.b = 20.0
        self._lo = self._span = np.zeros(0)
        self._gate_idx: list[int] = []
        self._osc_labels: list[str] = []
        self._osc_expert: list[int] = []
        self._nu_src: list[_Source] = []
        self._R_src: list[_Source] = []
        self._C_src: list[_Source] = []
        self._pairs: list[tuple[int, int]] = []
        self._phi_src: list[_Source] = []
        self._pair_w: list[float] = []
        self._drive = np.zeros((0, 0))  # (n_osc, n_slots) 0/1: oscillator k drives slot d

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_config(cls, cpg_cfg: Any, dof_slots: Sequence[str]) -> "CPGNetwork":
        """Build and validate a CPG from its config node (`cfg.cpg`) for a hand's DOF slots.

        Raises ValueError naming the offending key for: a key CpgConfig lacks, a wrong type, a
        slot the hand lacks, a range with min >= max, a coupling to a missing oscillator, an
        unknown shared expert. Omitted keys take CpgConfig's defaults.
        """
        if not (isinstance(cpg_cfg, Mapping) or OmegaConf.is_config(cpg_cfg)):
            _fail("cpg", f"expected a mapping, got {type(cpg_cfg).__name__}")
        cfg = OmegaConf.to_container(typed_cpg(cpg_cfg), resolve=True)
        net = cls()
        net.name = str(cfg["name"])
        net.slots = tuple(str(s) for s in dof_slots)
        net.selector = bool(cfg["selector"])
        net.initial_phase = str(cfg["initial_phase"])
        if net.initial_phase not in osc.INITIAL_PHASES:
            _fail("cpg.initial_phase", f"must be one of {list(osc.INITIAL_PHASES)}, "
                                       f"got {net.initial_phase!r}")
        constants = cfg["constants"]
        net.a, net.b = float(constants["a"]), float(constants["b"])
        w_default = float(constants["w"])
        for k, v in (("a", net.a), ("b", net.b)):
            if not v > 0:
                _fail(f"cpg.constants.{k}", f"must be > 0, got {v}")
        ranges = {k: _range(cfg["ranges"][k], f"cpg.ranges.{k}") for k in _RANGE_KINDS}

        experts = cfg.get("experts") or {}
        if not isinstance(experts, Mapping) or not experts:
            _fail("cpg.experts", "needs at least one expert (a mapping name → definition)")
        net.expert_names = tuple(str(e) for e in experts)
        if "gate" in net.expert_names:
            _fail("cpg.experts.gate", "'gate' is reserved for the selector's outputs; rename")
        if not net.selector and len(net.expert_names) > 1:
            _fail("cpg.selector", f"{len(net.expert_names)} experts need selector: true")
        shared = cfg.get("shared_frequency")
        if shared is not None and shared not in experts:
            _fail("cpg.shared_frequency", f"{shared!r} is not an expert {list(net.expert_names)}")
        # The shared expert comes first so its ν exists before the others point at it.
        order = ([shared] if shared is not None else []) + \
                [e for e in net.expert_names if e != shared]

        names: list[str] = []
        lo: list[float] = []
        hi: list[float] = []

        def source(value: Any, kind: str, name: str, key: str) -> _Source:
            if value is None:
                value = list(ranges[kind])
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                return _Source(None, float(value))
            r_lo, r_hi = _range(value, key)
            names.append(name)
            lo.append(r_lo)
            hi.append(r_hi)
            return _Source(len(names) - 1)

        built: dict[str, dict] = {}
        shared_nu: _Source | None = None
        for e in order:
            key = f"cpg.experts.{e}"
            spec = experts[e]
            oscs = spec["oscillators"]
            if not oscs:
                _fail(f"{key}.oscillators", "needs at least one oscillator")
            if shared_nu is None or e == shared:
                nu = source(spec.get("nu"), "nu", f"{e}.nu", f"{key}.nu")
                if e == shared:
                    shared_nu = nu
            else:
                nu = shared_nu  # this expert's own ν is not a learned output (docs)
            R_src, C_src = {}, {}
            for o, ospec in oscs.items():
                R_src[o] = source(ospec["R"], "R", f"{e}.R{_suffix(o)}", f"{key}.oscillators.{o}.R")
            for o, ospec in oscs.items():
                C_src[o] = source(ospec["C"], "C", f"{e}.C{_suffix(o)}", f"{key}.oscillators.{o}.C")
            couplings = []
            for n, cspec in enumerate(spec["couplings"]):
                ckey = f"{key}.couplings[{n}]"
                pair = cspec["between"]
                if not (isinstance(pair, (list, tuple)) and len(pair) == 2):
                    _fail(f"{ckey}.between", f"expected two oscillator names, got {pair!r}")
                for o in pair:
                    if o not in oscs:
                        _fail(f"{ckey}.between", f"oscillator {o!r} does not exist in expert "
                                                 f"{e} (it has {list(oscs)})")
                if pair[0] == pair[1]:
                    _fail(f"{ckey}.between", f"an oscillator cannot be coupled to itself ({pair[0]})")
                phi = source(cspec.get("phi"), "phi",
                             f"{e}.phi{_suffix(pair[0])}{_suffix(pair[1])}", f"{ckey}.phi")
                w = w_default if cspec["w"] is None else float(cspec["w"])
                couplings.append((pair[0], pair[1], phi, w))
            built[e] = dict(oscs=oscs, nu=nu, R=R_src, C=C_src, couplings=couplings)

        if net.selector:
            for e in net.expert_names:
                names.append(f"gate.{e}")
                lo.append(0.0)
                hi.append(1.0)
            net._gate_idx = list(range(len(names) - len(net.expert_names), len(names)))

        # Stack every expert's oscillators into one network (block-diagonal coupling).
        drive_rows = []
        for ei, e in enumerate(net.expert_names):
            b = built[e]
            base = len(net._osc_labels)
            local = {o: base + k for k, o in enumerate(b["oscs"])}
            driven_by: dict[str, str] = {}
            for o, ospec in b["oscs"].items():
                dkey = f"cpg.experts.{e}.oscillators.{o}.drives"
                drives = ospec["drives"]
                if not drives:
                    _fail(dkey, "list the DOF slot(s) this oscillator drives, e.g. [FE_I]")
                row = np.zeros(len(net.slots))
                for slot in drives:
                    if slot not in net.slots:
                        _fail(dkey, f"slot {slot!r} is not a DOF slot of this hand "
                                    f"{list(net.slots)}; drive one of those")
                    if slot in driven_by:
                        _fail(dkey, f"slot {slot!r} is already driven by {driven_by[slot]} in "
                                    f"expert {e}; one oscillator per slot per expert")
                    driven_by[slot] = o
                    row[net.slots.index(slot)] = 1.0
                drive_rows.append(row)
                net._osc_labels.append(f"{e}.{o}")
                net._osc_expert.append(ei)
                net._nu_src.append(b["nu"])
                net._R_src.append(b["R"][o])
                net._C_src.append(b["C"][o])
            for oi, oj, phi, w in b["couplings"]:
                net._pairs.append((local[oi], local[oj]))
                net._phi_src.append(phi)
                net._pair_w.append(w)
        net._drive = np.array(drive_rows).reshape(len(net._osc_labels), len(net.slots))
        net.output_names = tuple(names)
        net._lo = np.array(lo)
        net._span = np.array(hi) - net._lo
        return net

    # ------------------------------------------------------------------ properties
    @property
    def n_outputs(self) -> int:
        """Number of learner outputs (units) this CPG needs."""
        return len(self.output_names)

    @property
    def n_oscillators(self) -> int:
        return len(self._osc_labels)

    def ranges(self) -> dict[str, tuple[float, float]]:
        """Each learner output's range (name → (min, max), in `output_names`' order): y = 0 and 1
        map onto its ends (a gate's y onto [0, 1], before Eq 5 normalises the gates)."""
        return {n: (float(lo), float(lo + span)) for n, lo, span in zip(self.output_names, self._lo, self._span)}

    def drivers(self, slot: str) -> list[str]:
        """The oscillators ('expert.oscillator') driving a slot; empty: the slot is held at out = 0."""
        d = self.slots.index(slot)
        return [lab for lab, row in zip(self._osc_labels, self._drive) if row[d]]

    # ------------------------------------------------------------------ mapping y → behaviour
    def _check_y(self, y: Any) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        if y.shape != (self.n_outputs,):
            raise ValueError(f"CPG {self.name}: y must have shape ({self.n_outputs},), got {y.shape}")
        return y

    def _values(self, y: np.ndarray) -> np.ndarray:
        return self._lo + y * self._span

    @staticmethod
    def _gather(values: np.ndarray, sources: Sequence[_Source]) -> np.ndarray:
        return np.array([values[s.index] if s.index is not None else s.fixed for s in sources])

    def gates(self, y: Any) -> dict[str, float]:
        """s_j = y_sj / Σ_i y_si (Eq 5) per expert ('gate.C' → s). Without a selector: {} .

        If every gate output is 0 the experts are weighted equally (Eq 5 is undefined there).
        """
        y = self._check_y(y)
        if not self.selector:
            return {}
        g = y[self._gate_idx]
        total = g.sum()
        s = g / total if total > 0 else np.full(g.shape, 1.0 / g.size)
        return {f"gate.{e}": float(v) for e, v in zip(self.expert_names, s)}

    def decode(self, y: Any) -> dict[str, float]:
        """Learned parameters in physical units (name → value, ν in Hz, φ in rad); gates as s_j."""
        y = self._check_y(y)
        values = self._values(y)
        out = {n: float(v) for n, v in zip(self.output_names, values)}
        out.update(self.gates(y))
        return out

    def parameters(self, y: Any) -> dict[str, np.ndarray]:
        """Per-oscillator arrays (nu, amplitude, centre) and per-pair phase lags actually used."""
        values = self._values(self._check_y(y))
        return dict(nu=self._gather(values, self._nu_src),
                    amplitude=self._gather(values, self._R_src),
                    centre=self._gather(values, self._C_src),
                    phase_lag=self._gather(values, self._phi_src))

    def trajectory(self, y: Any, steps: int = 300, dt: float = 0.01) -> np.ndarray:
        """out (steps, len(slots)) in [0, 1]: each expert's clipped z on its slots, mixed by Eq 4.

        A slot no oscillator of an expert drives contributes out = 0 (the start posture).
        """
        y = self._check_y(y)
        p = self.parameters(y)
        phase_lag, coupling = osc.coupling_matrices(self.n_oscillators, self._pairs,
                                                    p["phase_lag"], self._pair_w)
        z = osc.integrate(p["nu"], p["amplitude"], p["centre"], phase_lag, coupling,
                          a=self.a, b=self.b, steps=steps, dt=dt,
                          initial_phase=self.initial_phase)
        weights = np.ones(self.n_oscillators)
        if self.selector:
            s = np.array(list(self.gates(y).values()))
            weights = s[self._osc_expert]
        return exact.matmul(osc.out_from_z(z), self._drive * weights[:, None])
