"""The rewards on kinematically known contraction sequences (no simulation: the flow is prescribed)."""
import numpy as np
import pytest

from pnd.scenes.peristalsis import reward as R


def test_uniform_translation_transports_area_times_shift():
    # a uniform tube of cross-section A: shifting every fluid element by s moves Q = A s
    # through every cross-section; V_f dx / L recovers it exactly
    A, L, s = 3e-4, 0.6, 0.013
    V = A * L
    assert R.transported_volume(s, V, L) == pytest.approx(A * s)


def _step_wave(n, L, actions, A_open):
    """Rigid, fully occluding step wave: section k % n is closed during action k.

    Kinematics (incompressible, the occlusion seals the tube): the fluid is
    trapped in the frame of the wave, so every fluid element moves forward
    by one section per action; Lagrangian particles carry equal volumes.
    """
    ell = L / n
    rng = np.random.default_rng(0)
    # fluid fills every section but the closed one (section 0 at the start)
    x = rng.uniform(ell, L, 20_000)
    xs = [x.copy()]
    gates = []
    for k in range(actions):
        g = np.zeros(n)
        g[k % n] = 1
        gates.append(g)
        if k > 0:
            x = x + ell  # unwrapped: particles cross x = L and keep counting
        xs.append(x.copy())
    V_f = A_open * (L - ell)
    return xs, gates, V_f, ell


@pytest.mark.parametrize("n", [5, 10])
def test_rigid_occluding_wave_gives_one_minus_one_over_n(n):
    L, A = 0.6, 2e-3
    xs, gates, V_f, ell = _step_wave(n, L, actions=3 * n + 1, A_open=A)
    dx = xs[-1].mean() - xs[0].mean()
    onsets = R.contraction_onsets(np.zeros(n), gates[0]) + sum(
        R.contraction_onsets(a, b) for a, b in zip(gates[:-1], gates[1:]))
    assert onsets == len(gates)
    S = onsets * R.stroke_volume(A * ell, r_min=0.0, radius=0.02, dim=3)
    # the first action only closes section 0 (no motion): transport happens in the others
    D = R.dimensionless_reward(dx, V_f, L, S)
    assert D == pytest.approx((1 - 1 / n) * (len(gates) - 1) / len(gates), rel=1e-12)


def test_sinusoidal_wave_kinematics_transport_matches_the_long_wave_theory():
    """Long-wave kinematics of a travelling wave A(x, t) = A0 - a cos(2 pi (x - c t) / L).

    In the frame of the wave the flow is steady, so the flux A (u - c) = -q is
    the same everywhere; we prescribe q = c A_min (the flux of the narrowest
    section), i.e. u = c (1 - A_min / A).  The time-mean flux through any
    fixed cross-section is then c (mean(A) - A_min) = c a, so one period
    T = L / c transports a L.  Equal-volume Lagrangian particles are advected
    with RK4 and V_f dx_com / L must recover a L: the flow is non-uniform
    (particles speed up and slow down), so this checks the normalisation
    beyond a rigid shift."""
    L, c, A0, a = 0.6, 0.06, 1e-3, 0.6e-3
    Amin = A0 - a
    T = L / c

    def area(x, t):
        return A0 - a * np.cos(2 * np.pi * (x - c * t) / L)

    def u(x, t):
        return c * (1 - Amin / area(x, t))

    # equal-volume Lagrangian particles: positions by inverting the cumulative area at t = 0
    xg = np.linspace(0, L, 200_001)
    cum = np.concatenate([[0], np.cumsum(0.5 * (area(xg[1:], 0) + area(xg[:-1], 0)) * np.diff(xg))])
    V = cum[-1]
    x = np.interp((np.arange(4000) + 0.5) / 4000 * V, cum, xg)
    x0 = x.copy()
    nsteps = 2000
    h = T / nsteps
    t = 0.0
    for _ in range(nsteps):
        k1 = u(x, t)
        k2 = u(x + 0.5 * h * k1, t + 0.5 * h)
        k3 = u(x + 0.5 * h * k2, t + 0.5 * h)
        k4 = u(x + h * k3, t + h)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
    dx = np.mean(x - x0)
    assert R.transported_volume(dx, V, L) == pytest.approx(a * L, rel=2e-3)


def test_swept_volume_counts_only_shrinking_sections():
    before = np.array([1.0, 2.0, 3.0])
    after = np.array([0.5, 2.5, 1.0])
    assert R.swept_volume(before, after) == pytest.approx(0.5 + 2.0)


def test_stroke_volume_and_onsets():
    assert R.stroke_volume(1.0, 0.0, 0.02, 3) == 1.0
    assert R.stroke_volume(1.0, 0.01, 0.02, 3) == pytest.approx(0.75)
    assert R.stroke_volume(1.0, 0.01, 0.02, 2) == pytest.approx(0.5)
    assert R.contraction_onsets([1, 0, 0], [1, 1, 0]) == 1  # holding is not a new contraction
    assert R.dimensionless_reward(0.1, 1.0, 1.0, 0.0) == 0.0


def test_agent_reward_is_a_positive_multiple_of_dx():
    r1 = R.agent_reward(1e-4, 2e-3, 0.24, 8e-4)
    r2 = R.agent_reward(3e-4, 2e-3, 0.24, 8e-4)
    assert r1 > 0 and r2 == pytest.approx(3 * r1)
