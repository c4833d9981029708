"""Eqs 9-12 (cpg_lab.cpg.oscillator): convergence, locking, start posture, ranges, Table 5."""
import numpy as np
import pytest

from cpg_lab.cpg import oscillator as osc

DT, STEPS, A = 0.01, 300, 20.0


def wrap(angle):
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def naive_euler_second_order(target, gain, steps, dt):
    """Independent explicit-Euler loop of ẍ = g (g/4 (X − x) − ẋ) from rest."""
    x, v, out = 0.0, 0.0, []
    for _ in range(steps):
        out.append(x)
        x, v = x + dt * v, v + dt * gain * (gain / 4 * (target - x) - v)
    return np.array(out)


@pytest.mark.parametrize("R", [0.05, 0.37, 1.0])
def test_amplitude_is_the_explicit_euler_solution_of_eq10(R):
    r = osc.amplitude_trajectory([R], A, STEPS, DT)[:, 0]
    np.testing.assert_allclose(r, naive_euler_second_order(R, A, STEPS, DT), rtol=1e-12, atol=1e-15)


def test_amplitude_converges_to_R_critically_damped_without_overshoot():
    R = np.random.default_rng(1).uniform(0.01, 1.0, size=20)
    r = osc.amplitude_trajectory(R, A, STEPS, DT)
    assert np.all(r[0] == 0.0)
    assert np.all(np.diff(r, axis=0) >= 0)                     # monotone: no oscillation
    assert np.all(r <= R * (1 + 1e-12))                        # no overshoot
    np.testing.assert_allclose(r[-1], R, rtol=1e-6)            # converged
    # critically damped, not overdamped: 95 % of R within half a second (step 46 with explicit Euler at a = 20)
    first_95 = np.argmax(r >= 0.95 * R, axis=0)
    assert np.all((first_95 >= 40) & (first_95 <= 50))
    # a slower (overdamped-like) gain would not get there by then
    slow = osc.amplitude_trajectory(R, A / 2, STEPS, DT)
    assert np.all(slow[first_95.max()] < 0.95 * R)


def test_centre_converges_to_C_and_z_oscillates_around_it():
    rng = np.random.default_rng(2)
    C = rng.uniform(0.0, 2.0, size=6)
    R = rng.uniform(0.2, 1.0, size=6)
    c = osc.centre_trajectory(C, 20.0, STEPS, DT)
    assert np.all(np.diff(c, axis=0) >= 0) and np.all(c <= C * (1 + 1e-12))
    np.testing.assert_allclose(c[-1], C, rtol=1e-6)
    nu = np.full(6, 5.0)  # 20 samples per period: the last period averages cos θ to 0
    z = osc.integrate(nu, R, C, steps=STEPS, dt=DT)
    np.testing.assert_allclose(z[-20:].mean(axis=0), R * C, atol=1e-6)
    np.testing.assert_allclose(z[-20:].max(axis=0) - z[-20:].min(axis=0), 2 * R, rtol=1e-3)


@pytest.mark.parametrize("phi", [-2.0, -0.7, 0.4, 1.5, 2.2])
def test_coupled_oscillators_lock_to_phi_when_frequencies_match(phi):
    pl, w = osc.coupling_matrices(2, [(0, 1)], [phi], [1.0])
    r = osc.amplitude_trajectory(np.ones(2), A, STEPS, DT)
    theta = osc.phase_trajectory(np.full(2, 3.0), r, pl, w, DT, np.zeros(2))
    psi = wrap(theta[:, 1] - theta[:, 0] - phi)
    assert abs(psi[0]) > 0.3                                   # it did start off the lag
    assert abs(psi[-1]) < 0.05


def test_detuned_oscillators_lock_only_within_the_coupling_strength():
    # dψ/dt = 2πΔν − (r_i + r_j) w sin ψ: a lock exists iff |2πΔν| <= (r_i + r_j) w = 2.
    pl, w = osc.coupling_matrices(2, [(0, 1)], [0.5], [1.0])
    r = osc.amplitude_trajectory(np.ones(2), A, 600, DT)
    weak = osc.phase_trajectory(np.array([3.0, 3.1]), r, pl, w, DT, np.zeros(2))
    psi = wrap(weak[:, 1] - weak[:, 0] - 0.5)
    np.testing.assert_allclose(psi[-1], np.arcsin(2 * np.pi * 0.1 / 2.0), atol=0.02)
    strong = osc.phase_trajectory(np.array([3.0, 4.0]), r, pl, w, DT, np.zeros(2))
    drift = np.diff(strong[:, 1] - strong[:, 0])
    assert drift[-100:].mean() > 0.5 * 2 * np.pi * 1.0 * DT      # keeps slipping: no lock


def test_locked_initial_phase_starts_and_stays_at_the_offsets_of_a_tree():
    lags = [1.1, -2.4, 0.6]                                     # CPG-C's φ12, φ13, φ34
    pl, w = osc.coupling_matrices(4, [(0, 1), (0, 2), (2, 3)], lags, [1.0] * 3)
    theta0 = osc.locked_phases(pl, w)
    np.testing.assert_allclose(theta0, [0.0, 1.1, -2.4, -1.8])
    r = osc.amplitude_trajectory(np.full(4, 0.6), A, STEPS, DT)
    theta = osc.phase_trajectory(np.full(4, 2.0), r, pl, w, DT, theta0)
    for (i, j), lag in zip([(0, 1), (0, 2), (2, 3)], lags):
        assert np.max(np.abs(wrap(theta[:, j] - theta[:, i] - lag))) < 1e-9
    with pytest.raises(ValueError, match="initial_phase"):
        osc.integrate([1.0], [1.0], [1.0], initial_phase="random")


def test_zero_amplitude_holds_the_start_posture():
    rng = np.random.default_rng(3)
    nu, C = rng.uniform(0, 6, 4), rng.uniform(0, 2, 4)
    pl, w = osc.coupling_matrices(4, [(0, 1), (0, 2), (2, 3)], rng.uniform(-3, 3, 3), [1.0] * 3)
    z = osc.integrate(nu, np.zeros(4), C, pl, w, steps=STEPS, dt=DT)
    q_min, q_max = np.radians([0, -15, 0, 0]), np.radians([90, 15, 90, 130])
    q = osc.q_des_from_out(osc.out_from_z(z), q_min, q_max)
    assert np.all(z == 0.0)
    assert np.all(q == q_min)


def test_start_state_is_the_start_posture_for_any_parameters():
    rng = np.random.default_rng(4)
    z = osc.integrate(rng.uniform(0, 6, 4), rng.uniform(0, 1, 4), rng.uniform(0, 2, 4))
    assert np.all(z[0] == 0.0)


def test_out_and_q_des_stay_in_range_for_random_in_range_parameters():
    rng = np.random.default_rng(5)
    q_min, q_max = np.radians([0, -15, 0, -15]), np.radians([90, 15, 90, 15])
    seen_clip_high = seen_clip_low = False
    for _ in range(100):
        pl, w = osc.coupling_matrices(4, [(0, 1), (0, 2), (2, 3)], rng.uniform(-3, 3, 3), [1.0] * 3)
        z = osc.integrate(rng.uniform(0, 6, 4), rng.uniform(0, 1, 4), rng.uniform(0, 2, 4), pl, w,
                          initial_phase=rng.choice(["zero", "locked"]))
        out = osc.out_from_z(z)
        seen_clip_high |= bool(np.any(z > 1))
        seen_clip_low |= bool(np.any(z < 0))
        assert out.shape == (STEPS, 4) and np.all((out >= 0) & (out <= 1))
        q = osc.q_des_from_out(out, q_min, q_max)
        assert np.all((q >= q_min - 1e-12) & (q <= q_max + 1e-12))
        np.testing.assert_array_equal(out, np.clip(z, 0, 1))
    assert seen_clip_high and seen_clip_low                      # the clip was exercised


# Table 5 of the paper (Appendix 7.2): out samples of the DLR index PIP, one per control step.
TABLE5 = {
    "small": [0.96, 0.89, 0.79, 0.65, 0.51, 0.36, 0.23, 0.14, 0.12,
              0.13, 0.19, 0.32, 0.45, 0.62, 0.76, 0.87, 0.94, 0.97],
    "medium": [0.98, 0.94, 0.85, 0.72, 0.56, 0.39, 0.26, 0.21, 0.18,
               0.19, 0.24, 0.34, 0.49, 0.66, 0.80, 0.91, 0.97, 0.98],
    "large": [0.97, 0.95, 0.90, 0.82, 0.71, 0.60, 0.49, 0.38, 0.25,
              0.26, 0.31, 0.39, 0.49, 0.61, 0.72, 0.83, 0.93, 0.97],
}


def fit_steady_oscillation(values):
    """Least squares z = R C + R cos(θ0 + 2πν dt k) over a grid of ν ∈ [3, 6] Hz and θ0."""
    k = np.arange(len(values))
    nu = np.linspace(3.0, 6.0, 121)[:, None, None]
    theta0 = np.linspace(0, 2 * np.pi, 360, endpoint=False)[None, :, None]
    cos = np.cos(theta0 + 2 * np.pi * nu * DT * k)               # (ν, θ0, samples)
    basis = np.stack([np.ones_like(cos), cos], axis=-1)
    gram = np.einsum("...ki,...kj->...ij", basis, basis)
    coef = np.linalg.solve(gram, np.einsum("...ki,k->...i", basis, values)[..., None])[..., 0]
    rms = np.sqrt(np.mean((np.einsum("...ki,...i->...k", basis, coef) - values) ** 2, axis=-1))
    rms = np.where(coef[..., 1] > 0, rms, np.inf)                 # R > 0 (θ0 takes the sign)
    i, j = np.unravel_index(np.argmin(rms), rms.shape)
    return rms[i, j], float(nu[i, 0, 0]), coef[i, j, 1], coef[i, j, 0] / coef[i, j, 1]


@pytest.mark.parametrize("column", sorted(TABLE5))
def test_table5_shape_is_reproducible_with_in_range_parameters(column):
    values = np.array(TABLE5[column])
    rms, nu, R, C = fit_steady_oscillation(values)
    assert rms < 0.03
    assert 0 <= nu <= 6 and 0 <= R <= 1 and 0 <= C <= 2          # Appendix 7.2 ranges
    out = osc.out_from_z(osc.integrate([nu], [R], [C], steps=STEPS, dt=DT))[:, 0]
    # once r and c have settled, some 18-step window of the real integrator matches the table
    errors = [np.max(np.abs(out[s:s + 18] - values)) for s in range(150, STEPS - 18)]
    assert min(errors) < 0.06
