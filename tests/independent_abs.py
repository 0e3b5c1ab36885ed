"""An independent implementation of the ABS equations of motion, typed from docs/model.md §3-5 for
the tests only. It shares no code with maneuverlib (not even the ship's loader): its terms are a
table of (derivative, monomial), its mass matrix is built here, so the library is compared with
something it did not make.
"""
import numpy as np


def _terms(vp, rp, delta, e, swap_cross_flow=False):
    """Return {force: [(derivative name, value of its monomial)]} of the three prime forces."""
    av, ar, ad = abs(vp), abs(rp), abs(delta)
    yvr, nvr = (av * rp, vp * ar) if swap_cross_flow else (vp * ar, av * rp)
    return {
        "X": [("Xvr", vp * rp), ("Xvv", vp * vp), ("Xrr", rp * rp), ("Xdd", delta * delta),
              ("Xvvn", vp * vp * e), ("Xddnn", delta * delta * e * e)],
        "Y": [("Ys", 1.0), ("Yv", vp), ("Yr", rp), ("Yvv", vp * av), ("Yvr", yvr), ("Yd", delta),
              ("Ydr", ad * rp), ("Ysn", e), ("Yvn", vp * e), ("Yrn", rp * e), ("Yvvn", vp * av * e),
              ("Ydn", delta * e)],
        "N": [("Ns", 1.0), ("Nv", vp), ("Nr", rp), ("Nvv", vp * av), ("Nrr", rp * ar), ("Nvr", nvr),
              ("Nd", delta), ("Ndr", ad * rp), ("Nsn", e), ("Nvn", vp * e), ("Nrn", rp * e),
              ("Nvvn", vp * av * e), ("Ndn", delta * e)],
    }


def thrust_set(eta):
    """Return the index of the (a, b, c) set: 1 for eta >= 2, 2 for 0 <= eta < 2, 3, 4 below."""
    return 0 if eta >= 2 else 1 if eta >= 0 else 2 if eta >= -1 else 3


def prime_forces(d, vp, rp, delta, eta, mistake=None):
    """Return (X', Y', N') for derivatives d given as a mapping name -> value (a, b, c: 4-lists).

    ``mistake`` makes one of the typical student mistakes (for the self-check tests).
    """
    i = 1 if mistake == "one_set" else thrust_set(eta)
    e = 1.0 if mistake == "no_loading" else eta - 1.0
    terms = _terms(vp, rp, delta, e, swap_cross_flow=mistake == "cross_flow")
    x = d["a"][i] + d["b"][i] * eta + d["c"][i] * eta**2 + sum(d[k] * m for k, m in terms["X"])
    y = sum(d[k] * m for k, m in terms["Y"])
    n = sum(d[k] * m for k, m in terms["N"])
    return x, y, n


def equations(d, L, rho, m_prime, iz_prime, u, v, r, delta, u_c, mistake=None):
    """Return (M, f) of the equations of motion M [u_dot, v_dot, r_dot] = f of docs/model.md §4."""
    half = rho / 2
    x, y, n = prime_forces(d, v / u, r * L / u, delta, u_c / u, mistake)
    m = half * L**3 * m_prime
    added = 0.0 if mistake == "no_added_mass" else 1.0
    lhs = np.array([[m - added * half * L**3 * d["Xup"], 0.0, 0.0],
                    [0.0, m - added * half * L**3 * d["Yvp"], -added * half * L**4 * d["Yrp"]],
                    [0.0, -added * half * L**4 * d["Nvp"],
                     half * L**5 * iz_prime - added * half * L**5 * d["Nrp"]]])
    rigid = 0.0 if mistake == "no_rigid_body" else 1.0
    sway_sign = 1.0 if mistake == "rigid_body_sign" else -1.0
    surge_sign = -1.0 if mistake == "surge_rigid_sign" else 1.0
    moment_length = 1.0 if mistake == "moment_length" else L
    rhs = np.array([half * L**2 * u**2 * x + rigid * surge_sign * m * v * r,
                    half * L**2 * u**2 * y + rigid * sway_sign * m * u * r,
                    half * L**2 * u**2 * n * moment_length])
    return lhs, rhs


def eom(d, L, rho, m_prime, iz_prime, u, v, r, delta, u_c, mistake=None):
    """Return [u_dot, v_dot, r_dot] from the equations of motion of docs/model.md §4."""
    lhs, rhs = equations(d, L, rho, m_prime, iz_prime, u, v, r, delta, u_c, mistake)
    return np.linalg.solve(lhs, rhs)


def derivatives_of(ship):
    """Return a ship's derivatives as the plain mapping this module uses."""
    import dataclasses
    return dataclasses.asdict(ship.derivatives)


def abs_eom(mistake=None):
    """Return a function with the student's signature of notebook 04, computed independently."""
    def f(t, state, ship, u_c, delta):
        return eom(derivatives_of(ship), ship.L_m, ship.rho_kg_m3, ship.m_prime, ship.Iz_prime,
                   float(state[0]), float(state[1]), float(state[2]), delta, u_c, mistake)
    return f


def equation_rhs(index, mistake=None):
    """Return fn(u, v, r, ship, u_c, delta): the right-hand side of equation index (0 surge, 1 sway, 2 yaw)."""
    def f(u, v, r, ship, u_c, delta):
        _, rhs = equations(derivatives_of(ship), ship.L_m, ship.rho_kg_m3, ship.m_prime, ship.Iz_prime,
                           u, v, r, delta, u_c, mistake)
        return rhs[index]
    return f
