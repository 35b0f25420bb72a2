"""Textbook systems for the tests of ``wheelshimmy.numerics`` (no shimmy code).

Each is a ``System`` with its analytic Jacobian; the closed-form answers the
tests compare with are stated next to each one.
"""

import numpy as np

from wheelshimmy.numerics.system import System


def hopf_normal_form(omega):
    """r' = r (mu - r^2), theta' = omega in Cartesian coordinates, p = [mu].

    Hopf at mu = 0; cycle radius sqrt(mu), period 2 pi / omega; multipliers
    1 and exp(-2 mu T); l1 = -2 / omega (Kuznetsov's normalisation).
    """
    def f(x, p):
        g = p[0] - (x[0] ** 2 + x[1] ** 2)
        return np.array([g * x[0] - omega * x[1], omega * x[0] + g * x[1]])

    def jac(x, p):
        X, Y = x
        g = p[0] - (X * X + Y * Y)
        return np.array([[g - 2 * X * X, -omega - 2 * X * Y], [omega - 2 * X * Y, g - 2 * Y * Y]])

    return System(f, jac)


def bautin_normal_form(omega):
    """r' = r (mu + r^2 - r^4), theta' = omega, p = [mu].

    Subcritical Hopf at mu = 0 (l1 = +2 / omega); cycles r^2 = (1 +- sqrt(1 +
    4 mu)) / 2 meet in a fold at mu = -1/4, r^2 = 1/2; the inner one is
    unstable, the outer one stable.
    """
    def f(x, p):
        r2 = x[0] ** 2 + x[1] ** 2
        g = p[0] + r2 - r2 * r2
        return np.array([g * x[0] - omega * x[1], omega * x[0] + g * x[1]])

    def jac(x, p):
        X, Y = x
        r2 = X * X + Y * Y
        g, dg = p[0] + r2 - r2 * r2, 1 - 2 * r2
        return np.array([[g + 2 * X * X * dg, -omega + 2 * X * Y * dg],
                         [omega + 2 * X * Y * dg, g + 2 * Y * Y * dg]])

    return System(f, jac)


def van_der_pol():
    """x'' - mu (1 - x^2) x' + x = 0, p = [mu]; at mu = 1 the period is
    6.663286859323130 (e.g. Hairer, Norsett & Wanner, or Wolfram's
    high-precision value)."""
    def f(x, p):
        return np.array([x[1], p[0] * (1 - x[0] ** 2) * x[1] - x[0]])

    def jac(x, p):
        return np.array([[0.0, 1.0], [-2 * p[0] * x[0] * x[1] - 1, p[0] * (1 - x[0] ** 2)]])

    return System(f, jac)


def van_der_pol_hopf():
    """x'' - (mu - x^2) x' + x = 0, p = [mu]: Hopf at mu = 0 with omega = 1,
    d Re(lambda)/d mu = 1/2 and l1 = -1/4 (Guckenheimer & Holmes' a = -1/8);
    averaging gives the cycle x ~ 2 sqrt(mu) cos t."""
    def f(x, p):
        return np.array([x[1], (p[0] - x[0] ** 2) * x[1] - x[0]])

    def jac(x, p):
        return np.array([[0.0, 1.0], [-2 * x[0] * x[1] - 1, p[0] - x[0] ** 2]])

    return System(f, jac)


def brusselator(exact_forms=False):
    """x' = a - (b + 1) x + x^2 y, y' = b x - x^2 y, p = [a, b].

    Equilibrium (a, b / a); Hopf curve b = 1 + a^2 with omega = a.  With
    ``exact_forms`` the closed-form second and third derivatives are given.
    """
    def f(x, p):
        a, b = p
        X, Y = x
        return np.array([a - (b + 1) * X + X * X * Y, b * X - X * X * Y])

    def jac(x, p):
        a, b = p
        X, Y = x
        return np.array([[-(b + 1) + 2 * X * Y, X * X], [b - 2 * X * Y, -X * X]])

    def d2(x, p, u, v):
        X, Y = x
        t = 2 * Y * u[0] * v[0] + 2 * X * (u[0] * v[1] + u[1] * v[0])
        return np.array([t, -t])

    def d3(x, p, u, v, w):
        t = 2 * (u[0] * v[0] * w[1] + u[0] * v[1] * w[0] + u[1] * v[0] * w[0])
        return np.array([t, -t])

    return System(f, jac, d2, d3) if exact_forms else System(f, jac)


def _limit_cycle_with_block(block):
    """The unit-circle cycle x' = (1 - r^2) x - y, y' = x + (1 - r^2) y (period
    2 pi, radial multiplier exp(-4 pi)) with a linear 2-D block (u, v)' =
    M(x, y, p) (u, v) that vanishes on the cycle: u = v = 0 stays invariant and
    the block's monodromy gives two more multipliers."""
    def f(z, p):
        x, y, u, v = z
        g = 1 - x * x - y * y
        M = block(x, y, p)[0]
        return np.concatenate([[g * x - y, x + g * y], M @ [u, v]])

    def jac(z, p):
        x, y, u, v = z
        g = 1 - x * x - y * y
        M, dMdx, dMdy = block(x, y, p)
        J = np.zeros((4, 4))
        J[:2, :2] = [[g - 2 * x * x, -1 - 2 * x * y], [1 - 2 * x * y, g - 2 * y * y]]
        J[2:, 0] = dMdx @ [u, v]
        J[2:, 1] = dMdy @ [u, v]
        J[2:, 2:] = M
        return J

    return System(f, jac)


def period_doubling_system():
    """The unit-circle cycle with a (u, v) block that turns at half the cycle's
    rate: in the frame rotated by theta/2 it is diag(p, -1), so over one period
    (rotation by pi) its monodromy is -diag(exp(2 pi p), exp(-2 pi)).  A
    multiplier crosses -1 at p = 0 (period doubling, by construction)."""
    def block(x, y, p):
        s, d = (p[0] - 1) / 2, (p[0] + 1) / 2
        M = np.array([[s + d * x, -0.5 + d * y], [0.5 + d * y, s - d * x]])
        return M, np.array([[d, 0], [0, -d]]), np.array([[0, d], [d, 0]])

    return _limit_cycle_with_block(block)


def torus_system(nu=0.3):
    """The unit-circle cycle with the constant block [[p, -nu], [nu, p]]: its
    multipliers are exp(2 pi (p +- i nu)), a complex pair that crosses the
    unit circle at p = 0 (Neimark-Sacker, by construction, for 2 nu not an
    integer)."""
    def block(x, y, p):
        zero = np.zeros((2, 2))
        return np.array([[p[0], -nu], [nu, p[0]]]), zero, zero

    return _limit_cycle_with_block(block)


def bautin_unfolding(omega):
    """r' = r (mu + beta r^2 - r^4), theta' = omega, p = [mu, beta]: the Hopf
    curve is mu = 0 for every beta, with l1 = 2 beta / omega, so a
    generalised Hopf (Bautin) point sits at beta = 0 (Kuznetsov Ch. 8);
    the fold of cycles is at mu = -beta^2 / 4 for beta > 0."""
    def f(x, p):
        r2 = x[0] ** 2 + x[1] ** 2
        g = p[0] + p[1] * r2 - r2 * r2
        return np.array([g * x[0] - omega * x[1], omega * x[0] + g * x[1]])

    def jac(x, p):
        X, Y = x
        r2 = X * X + Y * Y
        g, dg = p[0] + p[1] * r2 - r2 * r2, p[1] - 2 * r2
        return np.array([[g + 2 * X * X * dg, -omega + 2 * X * Y * dg],
                         [omega + 2 * X * Y * dg, g + 2 * Y * Y * dg]])

    return System(f, jac)


class ForcedHopfFlow:
    """The flow of the forced Hopf normal form z' = (mu + i omega0) z - |z|^2 z
    + F exp(i omega t) (x = Re z, y = Im z), p = [omega], written as a user's
    own integrator to show the plug-in interface of ``numerics.cycles``.

    In the frame rotating with the forcing, w = z exp(-i omega t), the
    responses of period 2 pi / omega are the equilibria of w' = (mu + i Delta
    - |w|^2) w + F, Delta = omega0 - omega: |w|^2 = R with R ((mu - R)^2 +
    Delta^2) = F^2; their multipliers are exp(lambda T), lambda the
    eigenvalues of that equilibrium (trace 2 (mu - 2 R), determinant
    (mu - R)(mu - 3 R) + Delta^2): a fold where the determinant vanishes, a
    torus where the trace does (with a positive determinant).
    """

    def __init__(self, mu, omega0, F):
        self.mu, self.omega0, self.F = mu, omega0, F

    def _f(self, t, z, omega):
        x, y = z[:2]
        g = self.mu - x * x - y * y
        return np.array([g * x - self.omega0 * y + self.F * np.cos(omega * t),
                         self.omega0 * x + g * y + self.F * np.sin(omega * t)])

    def _jac(self, z):
        x, y = z[:2]
        g = self.mu - x * x - y * y
        return np.array([[g - 2 * x * x, -self.omega0 - 2 * x * y],
                         [self.omega0 - 2 * x * y, g - 2 * y * y]])

    def __call__(self, x0, p, T):
        from scipy.integrate import solve_ivp

        def rhs(t, z):
            return np.concatenate([self._f(t, z, p[0]),
                                   (self._jac(z) @ z[2:].reshape(2, 2)).ravel()])
        sol = solve_ivp(rhs, (0.0, T), np.concatenate([x0, np.eye(2).ravel()]),
                        method="DOP853", rtol=1e-12, atol=1e-12)
        return sol.y[:2, -1], sol.y[2:, -1].reshape(2, 2)

    def samples(self, x0, p, T, m):
        from scipy.integrate import solve_ivp

        sol = solve_ivp(lambda t, z: self._f(t, z, p[0]), (0.0, T), x0, method="DOP853",
                        t_eval=T * np.arange(m) / m, rtol=1e-12, atol=1e-12)
        return sol.y.T

    def state(self, x0, p, T):
        from scipy.integrate import solve_ivp

        return solve_ivp(lambda t, z: self._f(t, z, p[0]), (0.0, T), x0, method="DOP853",
                         rtol=1e-12, atol=1e-12).y[:, -1]

    def response(self, omega, R):
        """x0 = Re w, y0 = Im w of the response with |w|^2 = R at frequency omega."""
        w = -self.F / (self.mu - R + 1j * (self.omega0 - omega))
        return np.array([w.real, w.imag])
