"""Brute-force numpy references for the SPH edge kinds (all pairs, minimum image)."""
import numpy as np

import pnd
from pnd.sph.kernels import dwdr_numpy, w_numpy


def pairs(xd, xs, box, h, same):
    """(i, j, d, r) of all pairs with r < h; d = min-image xd[i] - xs[j]."""
    d = xd[:, None, :] - xs[None, :, :]
    L = box.length
    for k in range(d.shape[2]):
        if box.periodic[k]:
            d[..., k] -= L[k] * np.floor(d[..., k] / L[k] + 0.5)
    r = np.sqrt((d ** 2).sum(-1))
    mask = r < h
    if same:
        np.fill_diagonal(mask, False)
    i, j = np.nonzero(mask)
    return i, j, d[i, j], r[i, j]


def W(kern, dim, r, h):
    return w_numpy(kern, dim, r, h)


def gradF(kern, dim, r, h):
    return dwdr_numpy(kern, dim, r, h) / r


def summation(dst, src, box, h, kern="lucy", same=True):
    i, j, d, r = pairs(dst["x"], src["x"], box, h, same)
    rho = np.zeros(len(dst["x"]))
    np.add.at(rho, i, src["m"][j] * W(kern, box.dim, r, h))
    if same:
        rho += dst["m"] * W(kern, box.dim, np.zeros(1), h)[0]
    return rho


def sph_force(dst, src, box, h, kern="lucy", same=True, pressure=True, visc=None, coef=0.0, bh2=0.0,
              approach_only=False, continuity=False):
    """(f, drho) on dst from src, the formulas of pnd.sph.forces."""
    i, j, d, r = pairs(dst["x"], src["x"], box, h, same)
    dim = box.dim
    F = gradF(kern, dim, r, h)
    mi, mj = dst["m"][i], src["m"][j]
    ri, rj = dst["rho"][i], src["rho"][j]
    vij = dst["v"][i] - src["v"][j]
    vr = (vij * d).sum(1)
    s = np.zeros_like(r)
    f = np.zeros((len(dst["x"]), dim))
    if pressure:
        s -= mi * mj * (dst["p"][i] / ri ** 2 + src["p"][j] / rj ** 2) * F
    if visc == "monaghan":
        on = np.ones_like(r, bool) if not approach_only else vr < 0
        s += np.where(on, mi * mj * coef * vr / (0.5 * (ri + rj) * (r ** 2 + bh2)) * F, 0.0)
    fp = s[:, None] * d
    if visc == "morris":
        fp += (coef * mi * mj / (ri * rj) * F)[:, None] * vij
    np.add.at(f, i, fp)
    drho = np.zeros(len(dst["x"]))
    if continuity:
        np.add.at(drho, i, mj * vr * F)
    return f, drho


def random_scene(dim, periodic, n=50, seed=0, L=1.0):
    rng = np.random.default_rng(seed)
    box = pnd.Box(np.zeros(dim), np.full(dim, L), periodic=(periodic,) * dim)
    x = rng.uniform(0, L, (n, dim))
    v = rng.normal(0, 0.1, (n, dim))
    m = rng.uniform(0.5, 1.5, n)
    rho = rng.uniform(950, 1050, n)
    return box, x, v, m, rho
