"""CPGs declared as data (conf/cpg/*.yaml → cpg_lab.cpg.network.CPGNetwork)."""
import functools
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from cpg_lab.cpg import CPGNetwork
from cpg_lab.cpg import oscillator as osc

CONF = Path(__file__).resolve().parents[1] / "conf"
SLOTS = ["FE_I", "AA_I", "FE_T", "ROT_T"]


@functools.lru_cache(maxsize=None)
def _compose(name, overrides, conf_dir):
    with initialize_config_dir(config_dir=str(conf_dir), version_base="1.3"):
        return compose(config_name=None, overrides=[f"+cpg={name}", *overrides]).cpg


def compose_cpg(name, overrides=(), conf_dir=CONF):
    """conf/cpg/<name>.yaml composed by Hydra (a primary config of our own: none)."""
    return _compose(name, tuple(overrides), conf_dir).copy()


def network(name, overrides=(), slots=SLOTS):
    return CPGNetwork.from_config(compose_cpg(name, overrides), slots)


def random_y(net, seed=0):
    return np.random.default_rng(seed).random(net.n_outputs)


@pytest.mark.parametrize("name,expected", [
    ("S", ["S.nu", "S.R1", "S.C1"]),
    ("M", ["M.nu", "M.R1", "M.R2", "M.C1", "M.C2", "M.phi12"]),
    ("C", ["C.nu", "C.R1", "C.R2", "C.R3", "C.R4", "C.C1", "C.C2", "C.C3", "C.C4",
           "C.phi12", "C.phi13", "C.phi34"]),
])
def test_single_cpgs_learn_the_parameters_of_the_spec_table(name, expected):
    net = network(name)
    assert list(net.output_names) == expected and net.n_outputs == len(expected)
    assert net.gates(random_y(net)) == {}


def test_H_is_C_M_S_with_one_frequency_and_three_gates():
    net = network("H")
    names = list(net.output_names)
    assert [n for n in names if n.endswith(".nu")] == ["C.nu"]
    assert names[-3:] == ["gate.C", "gate.M", "gate.S"]
    single = [n for e in "CMS" for n in network(e).output_names]
    assert names[:-3] == [n for n in single if n not in ("M.nu", "S.nu")]
    nu = net.parameters(random_y(net))["nu"]
    assert nu.shape == (7,) and np.all(nu == nu[0])


def test_H_can_give_each_expert_its_own_frequency_by_config():
    net = network("H", ["cpg.shared_frequency=null"])
    assert [n for n in net.output_names if n.endswith(".nu")] == ["C.nu", "M.nu", "S.nu"]
    net = network("H", ["cpg.shared_frequency=M"])
    assert [n for n in net.output_names if n.endswith(".nu")] == ["M.nu"]


@pytest.mark.parametrize("name", ["S", "M", "C", "H"])
def test_decode_maps_outputs_linearly_onto_the_appendix_ranges(name):
    net = network(name)
    ranges = {"nu": (0, 6), "R": (0, 1), "C": (0, 2), "phi": (-3, 3)}
    kind = lambda n: "phi" if ".phi" in n else n.split(".")[1].rstrip("0123456789")
    y = random_y(net, 7)
    decoded = net.decode(y)
    for n, v in zip(net.output_names, y):
        if n.startswith("gate."):
            continue
        lo, hi = ranges[kind(n)]
        assert decoded[n] == pytest.approx(lo + v * (hi - lo), rel=1e-12)
    if net.selector:
        g = y[-3:]
        for e, s in zip("CMS", g / g.sum()):
            assert decoded[f"gate.{e}"] == pytest.approx(s)


@pytest.mark.parametrize("name", ["S", "M", "C", "H"])
def test_trajectory_is_in_unit_range_with_one_column_per_slot(name):
    net = network(name)
    for seed in range(20):
        out = net.trajectory(random_y(net, seed), steps=300, dt=0.01)
        assert out.shape == (300, 4) and np.all((out >= 0) & (out <= 1))
        assert np.all(out[0] == 0)                                  # the hand starts straight


def test_S_drives_all_four_slots_together():
    net = network("S")
    out = net.trajectory(random_y(net, 1))
    assert out[:, 0].std() > 0
    for d in range(1, 4):
        np.testing.assert_array_equal(out[:, d], out[:, 0])


def test_M_shares_N1_between_FE_I_and_FE_T_and_N2_between_AA_I_and_ROT_T():
    net = network("M")
    assert net.drivers("FE_I") == net.drivers("FE_T") == ["M.N1"]
    assert net.drivers("AA_I") == net.drivers("ROT_T") == ["M.N2"]
    for seed in range(5):
        out = net.trajectory(random_y(net, seed))
        np.testing.assert_array_equal(out[:, 0], out[:, 2])
        np.testing.assert_array_equal(out[:, 1], out[:, 3])
        assert not np.array_equal(out[:, 0], out[:, 1])


def test_C_drives_each_slot_with_its_own_oscillator():
    net = network("C")
    assert [net.drivers(s) for s in SLOTS] == [["C.N1"], ["C.N2"], ["C.N3"], ["C.N4"]]
    out = net.trajectory(random_y(net, 2))
    for i in range(4):
        for j in range(i + 1, 4):
            assert not np.array_equal(out[:, i], out[:, j])


def test_C_trajectory_is_the_oscillator_equations_with_the_decoded_parameters():
    net = network("C")
    y = random_y(net, 3)
    p = net.decode(y)
    pl, w = osc.coupling_matrices(4, [(0, 1), (0, 2), (2, 3)],
                                  [p["C.phi12"], p["C.phi13"], p["C.phi34"]], [1.0] * 3)
    z = osc.integrate(np.full(4, p["C.nu"]), [p[f"C.R{i}"] for i in range(1, 5)],
                      [p[f"C.C{i}"] for i in range(1, 5)], pl, w, a=20, b=20)
    np.testing.assert_allclose(net.trajectory(y), np.clip(z, 0, 1), rtol=0, atol=1e-12)


def test_H_mixes_the_experts_outs_with_the_normalised_gates():
    h, c, m, s = network("H"), network("C"), network("M"), network("S")
    y = random_y(h, 4)
    by_name = dict(zip(h.output_names, y))
    pick = lambda net: np.array([by_name[n] if n in by_name else by_name["C.nu"]
                                 for n in net.output_names])      # shared ν: C's unit, same range
    gates = h.gates(y)
    assert sum(gates.values()) == pytest.approx(1.0)
    expected = sum(gates[f"gate.{e}"] * net.trajectory(pick(net))
                   for e, net in (("C", c), ("M", m), ("S", s)))
    np.testing.assert_allclose(h.trajectory(y), expected, rtol=0, atol=1e-12)


def test_all_zero_gates_weight_the_experts_equally():
    h = network("H")
    y = random_y(h, 5)
    y[-3:] = 0.0
    assert list(h.gates(y).values()) == pytest.approx([1 / 3] * 3)


def test_a_slot_no_oscillator_drives_is_held_at_the_start_posture():
    cfg = OmegaConf.to_container(compose_cpg("S"))
    cfg["experts"]["S"]["oscillators"]["N1"]["drives"] = ["FE_I"]
    net = CPGNetwork.from_config(cfg, SLOTS)
    out = net.trajectory(random_y(net, 6))
    assert out[:, 0].std() > 0
    assert np.all(out[:, 1:] == 0) and net.drivers("AA_I") == []


def test_a_fixed_parameter_is_not_learned():
    net = network("C", ["+cpg.experts.C.oscillators.N1.R=0.5"])
    assert "C.R1" not in net.output_names and net.n_outputs == 11
    assert net.parameters(random_y(net))["amplitude"][0] == 0.5


def test_locked_initial_phase_is_a_config_choice():
    zero, locked = network("C"), network("C", ["cpg.initial_phase=locked"])
    y = random_y(zero, 8)
    assert not np.array_equal(zero.trajectory(y), locked.trajectory(y))


def test_a_new_topology_is_a_new_yaml_file_only(tmp_path):
    (tmp_path / "cpg").mkdir()
    (tmp_path / "cpg" / "ring.yaml").write_text(
        (CONF / "cpg" / "S.yaml").read_text().split("experts:")[0] + """experts:
  ring:
    nu: 2.0
    oscillators:
      N1: {drives: [FE_I]}
      N2: {drives: [FE_T]}
      N3: {drives: [AA_I, ROT_T], C: [0.5, 1.5]}
    couplings:
      - {between: [N1, N2], phi: 3.0}
      - {between: [N2, N3]}
      - {between: [N3, N1], w: 0.5}
""")
    net = CPGNetwork.from_config(compose_cpg("ring", conf_dir=tmp_path), SLOTS)
    assert "ring.nu" not in net.output_names and "ring.phi12" not in net.output_names
    assert {"ring.phi23", "ring.phi31", "ring.C3"} <= set(net.output_names)
    assert net.decode(np.zeros(net.n_outputs))["ring.C3"] == 0.5
    out = net.trajectory(random_y(net))
    np.testing.assert_array_equal(out[:, 1], out[:, 3])


# ---------------------------------------------------------------------- errors before any trial
def test_driving_a_slot_the_hand_lacks_is_refused():
    with pytest.raises(ValueError, match=r"cpg\.experts\.C\.oscillators\.N4\.drives: .*'ROT_T'"):
        network("C", slots=["FE_I", "AA_I", "FE_T"])


@pytest.mark.parametrize("override,key", [
    ("cpg.ranges.R=[1.0,0.5]", r"cpg\.ranges\.R"),
    ("+cpg.experts.C.oscillators.N2.C=[1.0,1.0]", r"cpg\.experts\.C\.oscillators\.N2\.C"),
    ("+cpg.experts.C.couplings.0.phi=[2,-2]", r"cpg\.experts\.C\.couplings\[0\]\.phi"),
])
def test_a_range_with_min_not_below_max_is_refused(override, key):
    with pytest.raises(ValueError, match=key + r": range .* min < max"):
        network("C", [override])


def test_a_coupling_to_a_missing_oscillator_is_refused():
    with pytest.raises(ValueError, match=r"cpg\.experts\.M\.couplings\[0\]\.between: "
                                         r"oscillator 'N3' does not exist"):
        network("M", ["cpg.experts.M.couplings.0.between=[N1,N3]"])


@pytest.mark.parametrize("override,key", [
    ("+cpg.experts.C.oscillators.N1.drive=[FE_I]", r"cpg\.experts\.C\.oscillators\.N1\.drive: no such key \(allowed here: drives, R, C\)"),
    ("cpg.shared_frequency=X", r"cpg\.shared_frequency"),
    ("cpg.initial_phase=random", r"cpg\.initial_phase"),
    ("cpg.constants.a=0", r"cpg\.constants\.a"),
])
def test_other_config_mistakes_name_their_key(override, key):
    with pytest.raises(ValueError, match=key):
        network("H" if "shared" in override else "C", [override])


def test_a_wrongly_sized_y_is_refused():
    net = network("S")
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        net.trajectory(np.zeros(4))
