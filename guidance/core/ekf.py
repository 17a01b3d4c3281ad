"""EKF prediction (15)-(16), measurement update (17)-(20) and the Jacobian of (11), compiled.

``tab`` is the GHAME3 table array of :mod:`guidance.core.tables`. See :mod:`guidance.ekf`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from guidance.core.dynamics import derivative_jacobians, measurement_jacobian
from guidance.core.errors import OK

N_AUG = 8


@njit(cache=True)
def matmul(a, b):
    """``a @ b`` summed in index order (no BLAS, so no thread-count dependence)."""
    n, k = a.shape
    m = b.shape[1]
    out = np.zeros((n, m))
    for i in range(n):
        for j in range(m):
            acc = 0.0
            for c in range(k):
                acc += a[i, c] * b[c, j]
            out[i, j] = acc
    return out


@njit(cache=True)
def augmented_jacobian(tab, xa, u):
    """f_a(x_a, u) of (11) and F = d f_a / d x_a: ``(status, bad_value, fa (8,), F (8, 8))``."""
    fa = np.zeros(N_AUG)
    big_f = np.zeros((N_AUG, N_AUG))
    f = np.empty(4)
    f_x = np.empty((4, 4))
    f_u = np.empty((4, 2))
    f_beta = np.empty((4, 4))
    st, bad = derivative_jacobians(tab, xa[:4], u, xa[4:], f, f_x, f_u, f_beta)
    if st != OK:
        return st, bad, fa, big_f
    fa[:4] = f
    big_f[:4, :4] = f_x
    big_f[:4, 4:] = f_beta
    return OK, 0.0, fa, big_f


@njit(cache=True)
def predict(tab, xa, p, q, u, dt_s):
    """Second-order prediction (15) ``x + f dt + F f dt^2/2`` and (16) ``Phi P Phi' + Q``.

    ``xa`` (8,), ``p``, ``q`` (8, 8), ``u`` (2,). Returns ``(status, bad_value, x-, P-)``.
    """
    st, bad, fa, big_f = augmented_jacobian(tab, xa, u)
    if st != OK:
        return st, bad, xa.copy(), p.copy()
    half = 0.5 * dt_s * dt_s
    x_new = np.empty(N_AUG)
    for i in range(N_AUG):
        ff = 0.0
        for j in range(N_AUG):
            ff += big_f[i, j] * fa[j]
        x_new[i] = xa[i] + fa[i] * dt_s + ff * half
    phi = np.empty((N_AUG, N_AUG))
    for i in range(N_AUG):
        for j in range(N_AUG):
            phi[i, j] = (1.0 if i == j else 0.0) + big_f[i, j] * dt_s
    p_new = matmul(matmul(phi, p), phi.T.copy()) + q
    return OK, 0.0, x_new, p_new


@njit(cache=True)
def inverse(a):
    """Inverse by Gauss-Jordan elimination with partial pivoting (no LAPACK: reproducible)."""
    n = a.shape[0]
    w = a.copy()
    inv = np.eye(n)
    for c in range(n):
        piv = c
        for r in range(c + 1, n):
            if abs(w[r, c]) > abs(w[piv, c]):
                piv = r
        if piv != c:
            for j in range(n):
                w[c, j], w[piv, j] = w[piv, j], w[c, j]
                inv[c, j], inv[piv, j] = inv[piv, j], inv[c, j]
        d = w[c, c]
        for j in range(n):
            w[c, j] /= d
            inv[c, j] /= d
        for r in range(n):
            if r != c:
                f = w[r, c]
                if f != 0.0:
                    for j in range(n):
                        w[r, j] -= f * w[c, j]
                        inv[r, j] -= f * inv[c, j]
    return inv


@njit(cache=True)
def gain(p, r, big_h):
    """Gain (17) ``K = P H' S^-1`` with ``S = H P H' + R``."""
    pht = matmul(p, big_h.T.copy())
    s = matmul(big_h, pht) + r
    return matmul(pht, inverse(s))


@njit(cache=True)
def joseph_covariance(p, r, k, big_h):
    """Joseph covariance update (18) ``(I - K H) P (I - K H)' + K R K'``."""
    i_kh = np.eye(p.shape[0]) - matmul(k, big_h)
    return matmul(matmul(i_kh, p), i_kh.T.copy()) + matmul(matmul(k, r), k.T.copy())


@njit(cache=True)
def joseph_update(xa, p, r, z, y_pred, big_h):
    """Gain (17), Joseph covariance update (18) and state update (19)-(20).

    ``K = P H' S^-1`` with ``S = H P H' + R``; ``x+ = x + K (z - h)``;
    ``P+ = (I - K H) P (I - K H)' + K R K'``. Returns ``(x+, P+)``.
    """
    n = xa.shape[0]
    k = gain(p, r, big_h)
    resid = z - y_pred
    x_new = xa.copy()
    for i in range(n):
        acc = 0.0
        for j in range(resid.shape[0]):
            acc += k[i, j] * resid[j]
        x_new[i] += acc
    return x_new, joseph_covariance(p, r, k, big_h)


@njit(cache=True)
def update(tab, xa, p, r, z, u):
    """Measurement (13) at the estimate and the update (17)-(20) in one call.

    ``xa`` (8,), ``p`` (8, 8), ``r`` (7, 7), ``z`` (7,) measured, ``u`` (2,) the control in
    effect when ``z`` was taken. Returns ``(status, bad_value, x+, P+)``.
    """
    y_pred = np.empty(7)
    big_h = np.empty((7, N_AUG))
    st, bad = measurement_jacobian(tab, xa[:4], u, xa[4:], True, y_pred, big_h)
    if st != OK:
        return st, bad, xa.copy(), p.copy()
    x_new, p_new = joseph_update(xa, p, r, z, y_pred, big_h)
    return OK, 0.0, x_new, p_new


@njit(cache=True)
def update_iterated(tab, xa, p, r, z, u, iterations):
    """Iterated update (the IEKF): (17)-(20) relinearised ``iterations`` times (at least once).

    ``x_{i+1} = x- + K_i (z - h(x_i) - H_i (x- - x_i))`` with ``K_i`` from ``H_i`` at ``x_i``,
    then (18) with the last ``K, H``. One iteration gives :func:`update`'s bits. Returns
    ``(status, bad_value, x+, P+)``.
    """
    n = xa.shape[0]
    y_pred = np.empty(7)
    big_h = np.empty((7, n))
    xi = xa.copy()
    k = np.zeros((n, 7))
    for _ in range(max(1, iterations)):
        st, bad = measurement_jacobian(tab, xi[:4], u, xi[4:], True, y_pred, big_h)
        if st != OK:
            return st, bad, xa.copy(), p.copy()
        k = gain(p, r, big_h)
        resid = z - y_pred
        for j in range(7):
            acc = 0.0
            for c in range(n):
                acc += big_h[j, c] * (xa[c] - xi[c])
            resid[j] -= acc
        x_new = xa.copy()
        for i in range(n):
            acc = 0.0
            for j in range(7):
                acc += k[i, j] * resid[j]
            x_new[i] += acc
        xi = x_new
    return OK, 0.0, xi, joseph_covariance(p, r, k, big_h)


@njit(cache=True)
def clipped_estimate(xa, p, limit, clipped_steps):
    """The estimate handed to the controller: ``(x (4,), beta clipped to +-limit, beta std)``.

    Like ``np.clip`` (a NaN stays NaN). ``clipped_steps`` (4,) int is incremented in place
    where ``|beta| >= limit``.
    """
    x = xa[:4].copy()
    beta = np.empty(4)
    std = np.empty(4)
    for i in range(4):
        b = xa[4 + i]
        std[i] = np.sqrt(p[4 + i, 4 + i])
        if abs(b) >= limit:
            clipped_steps[i] += 1
        if b < -limit:
            b = -limit
        elif b > limit:
            b = limit
        beta[i] = b
    return x, beta, std


@njit(cache=True)
def update_clipped(tab, xa, p, r, z, u, limit, clipped_steps):
    """:func:`update`, then :func:`clipped_estimate` of the new estimate, in one call.

    Returns ``(status, bad_value, x+, P+, x (4,), beta (4,), beta std (4,))``; on a status the
    last three are meaningless and ``clipped_steps`` is left as it was.
    """
    st, bad, x_new, p_new = update(tab, xa, p, r, z, u)
    if st != OK:
        none = np.empty(4)
        return st, bad, x_new, p_new, none, none, none
    x, beta, std = clipped_estimate(x_new, p_new, limit, clipped_steps)
    return OK, 0.0, x_new, p_new, x, beta, std


@njit(cache=True)
def beta_nees(xa, p, beta_true):
    """NEES of the filter's beta against ``beta_true``: ``e' P_beta^-1 e`` (LAPACK solve)."""
    err = xa[4:] - beta_true
    sol = np.linalg.solve(np.ascontiguousarray(p[4:, 4:]), err)
    return np.dot(err, sol)
