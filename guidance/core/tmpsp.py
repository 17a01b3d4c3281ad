"""Euler rollout (50), output sensitivities (32)-(33) and the constraint rows (38), (42), compiled.

``tab`` is the GHAME3 table array of :mod:`guidance.core.tables`. See :mod:`guidance.tmpsp`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from guidance.core import lapack, qp
from guidance.core.dynamics import derivative_jacobians
from guidance.core.errors import BOX_ALPHA, BOX_THROTTLE, OK
from guidance.core.tables import interp_columns

N_OUT = 3  # Y = [h, v, gamma]


@njit(cache=True)
def _dot4(a, i, b, c):
    """``(a @ b)[i, c]`` for a 4-row ``b``, summed in index order (no BLAS: reproducible)."""
    return a[i, 0] * b[0, c] + a[i, 1] * b[1, c] + a[i, 2] * b[2, c] + a[i, 3] * b[3, c]


@njit(cache=True)
def rollout(tab, x1, u, beta, step_s):
    """Euler rollout (50) with the discrete Jacobians dF/dX = I + h df/dX, dF/dU = h df/dU.

    ``x1`` (4,), ``u`` (n, 2), ``beta`` (4,). Returns ``(status, bad_value, x, f_x, f_u)`` with
    ``x`` (n+1, 4), ``f_x`` (n, 4, 4), ``f_u`` (n, 4, 2); on a status the arrays are partial.
    """
    n = u.shape[0]
    x = np.empty((n + 1, 4))
    fxs = np.empty((n, 4, 4))
    fus = np.empty((n, 4, 2))
    f = np.empty(4)
    f_beta = np.empty((4, 4))
    x[0] = x1
    for j in range(n):
        st, bad = derivative_jacobians(tab, x[j], u[j], beta, f, fxs[j], fus[j], f_beta)
        if st != OK:
            return st, bad, x, fxs, fus
        for i in range(4):
            x[j + 1, i] = x[j, i] + step_s * f[i]
            for c in range(4):
                fxs[j, i, c] = (1.0 if i == c else 0.0) + step_s * fxs[j, i, c]
            for c in range(2):
                fus[j, i, c] = step_s * fus[j, i, c]
    return OK, 0.0, x, fxs, fus


@njit(cache=True)
def sensitivity_matrix(f_x, f_u):
    """Stacked B^k_j of (32) from the recursion (33), formed forwards (see guidance.tmpsp).

    ``f_x`` (n, 4, 4), ``f_u`` (n, 4, 2). Returns G, shape (3 n, 2 n): block (k, j) is the
    sensitivity of output node k+2 to control j+1 (zero for j > k).
    """
    n = f_u.shape[0]
    nv = 2 * n
    big_g = np.zeros((N_OUT * n, nv))
    sens = np.zeros((4, nv))
    new = np.empty((4, nv))
    for k in range(n):
        if k:
            a = f_x[k]
            for i in range(4):
                for c in range(2 * k):  # columns of later controls are still zero
                    new[i, c] = _dot4(a, i, sens, c)
            for i in range(4):
                for c in range(2 * k):
                    sens[i, c] = new[i, c]
        for i in range(4):
            sens[i, 2 * k] = f_u[k, i, 0]
            sens[i, 2 * k + 1] = f_u[k, i, 1]
        for i in range(N_OUT):
            for c in range(2 * k + 2):
                big_g[N_OUT * k + i, c] = sens[i, c]
    return big_g


@njit(cache=True)
def window_linearisation(tab, x1, u, beta, step_s):
    """Rollout (50) and stacked sensitivities (32) of one window in one call.

    Returns ``(status, bad_value, x, G)``, shapes (n+1, 4) and (3 n, 2 n).
    """
    st, bad, x, fxs, fus = rollout(tab, x1, u, beta, step_s)
    if st != OK:
        return st, bad, x, np.empty((0, 0))
    return OK, 0.0, x, sensitivity_matrix(fxs, fus)


@njit(cache=True)
def terminal_sensitivity(f_x, f_u):
    """B^N_j for j = 1..N-1 side by side, shape (3, 2 (N-1)), by the recursion (33) backwards."""
    n = f_u.shape[0]
    out = np.zeros((N_OUT, 2 * n))
    a = np.eye(4)
    tmp = np.empty((4, 4))
    for j in range(n, 0, -1):
        fu = f_u[j - 1]
        for i in range(N_OUT):
            for c in range(2):
                out[i, 2 * (j - 1) + c] = (
                    a[i, 0] * fu[0, c]
                    + a[i, 1] * fu[1, c]
                    + a[i, 2] * fu[2, c]
                    + a[i, 3] * fu[3, c]
                )
        fx = f_x[j - 1]
        for i in range(4):
            for c in range(4):
                tmp[i, c] = (
                    a[i, 0] * fx[0, c]
                    + a[i, 1] * fx[1, c]
                    + a[i, 2] * fx[2, c]
                    + a[i, 3] * fx[3, c]
                )
        a[:, :] = tmp
    return out


@njit(cache=True)
def constraint_rows(u, u_min, u_max, rate_max, step_s, has_prev, alpha_prev, period_s):
    """``A dU <= b`` of (38) and the corrected (42), plus the start-of-window alpha rows.

    Rows: magnitude upper (C1) and lower (C2) for every control, alpha rate up (C3) and down
    (C4) for k = 1..Ny-2, then (``has_prev``) the first alpha against ``alpha_prev`` over
    ``period_s``. ``u`` (n, 2); returns A (rows, 2 n) and b (rows,).
    """
    n = u.shape[0]
    nv = 2 * n
    n_rate = n - 1 if n >= 2 else 0
    rows = 2 * nv + 2 * n_rate + (2 if has_prev else 0)
    a = np.zeros((rows, nv))
    # The negated blocks hold -0.0 where the Python -eye/-P did, so A is the same to the bit.
    a[nv : 2 * nv] = -0.0
    a[2 * nv + n_rate : 2 * nv + 2 * n_rate] = -0.0
    if has_prev:
        a[rows - 1] = -0.0
    b = np.empty(rows)
    for i in range(nv):
        a[i, i] = 1.0
        a[nv + i, i] = -1.0
        uf = u[i // 2, i % 2]
        b[i] = u_max[i % 2] - uf
        b[nv + i] = uf - u_min[i % 2]
    lim = step_s * rate_max
    r0 = 2 * nv
    for k in range(n_rate):
        du_alpha = u[k + 1, 0] - u[k, 0]
        a[r0 + k, 2 * k] = -1.0
        a[r0 + k, 2 * k + 2] = 1.0
        a[r0 + n_rate + k, 2 * k] = 1.0
        a[r0 + n_rate + k, 2 * k + 2] = -1.0
        b[r0 + k] = lim - du_alpha
        b[r0 + n_rate + k] = lim + du_alpha
    if has_prev:
        r1 = r0 + 2 * n_rate
        lim0 = period_s * rate_max
        a[r1, 0] = 1.0
        a[r1 + 1, 0] = -1.0
        b[r1] = alpha_prev + lim0 - u[0, 0]
        b[r1 + 1] = u[0, 0] - (alpha_prev - lim0)
    return a, b


@njit(cache=True)
def window_objective(tab, x1, u, beta, step_s, y_ref, q_bar, r_bar):
    """Rollout, G and the tracking objective's ``H = G' Q G + R``, ``g = -G' Q dY*`` ((34)).

    As :func:`guidance.tmpsp.solve_window` forms them (the products by BLAS, like numpy's
    ``@``). Returns ``(status, bad_value, x, G, H, g)``; on a status only ``x`` is meaningful.
    """
    st, bad, x, big_g = window_linearisation(tab, x1, u, beta, step_s)
    if st != OK:
        return st, bad, x, big_g, np.empty((0, 0)), np.empty(0)
    n = u.shape[0]
    err = np.empty(N_OUT * n)
    for k in range(n):
        for i in range(N_OUT):
            err[N_OUT * k + i] = y_ref[k, i] - x[k + 1, i]
    gq = np.ascontiguousarray(big_g.T) * q_bar
    hess = gq @ big_g
    for i in range(2 * n):
        hess[i, i] += r_bar[i]
    grad = -gq @ err
    return OK, 0.0, x, big_g, hess, grad


@njit(cache=True)
def window_qp(
    tab,
    x1,
    u,
    beta,
    step_s,
    y_ref,
    q_bar,
    r_bar,
    u_min,
    u_max,
    rate_max,
    has_prev,
    alpha_prev,
    period_s,
):
    """One T-MPSP iteration's problem in one call: rollout, G, the QP's H and g, and ``A dU <= b``.

    :func:`window_objective` then :func:`constraint_rows`. Returns ``(status, bad_value, x, G,
    H, g, A, b)``; on a status only ``x`` is meaningful.
    """
    st, bad, x, big_g, hess, grad = window_objective(tab, x1, u, beta, step_s, y_ref, q_bar, r_bar)
    if st != OK:
        e2 = np.empty((0, 0))
        e1 = np.empty(0)
        return st, bad, x, big_g, e2, e1, e2, e1
    a, b = constraint_rows(u, u_min, u_max, rate_max, step_s, has_prev, alpha_prev, period_s)
    return OK, 0.0, x, big_g, hess, grad, a, b


@njit(cache=True)
def _clip(v, lo, hi):
    """``np.clip(v, lo, hi)`` of one float, to the bit.

    numpy's clip with array bounds is ``min(max(v, lo), hi)`` with ``max(a, b) = a > b ? a : b``
    (the bound on a tie, so the bound's sign of zero) and a NaN kept.
    """
    if v == v:
        v = v if v > lo else lo
        v = v if v < hi else hi
    return v


@njit(cache=True)
def clip_box(u, u_min, u_max):
    """``np.clip(u, u_min, u_max)`` for ``u`` (n, 2) and bounds (2,), to the bit (:func:`_clip`)."""
    out = np.empty_like(u)
    for j in range(u.shape[0]):
        for c in range(2):
            out[j, c] = _clip(u[j, c], u_min[c], u_max[c])
    return out


@njit(cache=True)
def project_box(u, u_min, u_max, box_tol):
    """Bring a control leaving the QP (43) onto the box (5), in place; ``u`` (n, 2).

    The QP holds its box rows to DAQP's primal tolerance, so an optimum on a bound can lie up
    to ``box_tol`` outside it: such a control is set to the bound (one within the box is not
    touched, so its bits stay). Returns ``(status, value)``: ``OK`` and 0.0, or ``BOX_ALPHA`` /
    ``BOX_THROTTLE`` and the first control further out than ``box_tol`` (left as it is). NaN
    is left to the rollout, which reports it.
    """
    for j in range(u.shape[0]):
        for c in range(2):
            v = u[j, c]
            if v < u_min[c]:
                if u_min[c] - v > box_tol:
                    return (BOX_ALPHA if c == 0 else BOX_THROTTLE), v
                u[j, c] = u_min[c]
            elif v > u_max[c]:
                if v - u_max[c] > box_tol:
                    return (BOX_ALPHA if c == 0 else BOX_THROTTLE), v
                u[j, c] = u_max[c]
    return OK, 0.0


@njit(cache=True)
def window_solve_qp(
    tab,
    x1,
    u_init,
    beta,
    step_s,
    y_ref,
    q_bar,
    r_bar,
    u_min,
    u_max,
    rate_max,
    has_prev,
    alpha_prev,
    period_s,
    max_iterations,
    tolerance,
    settings,
):
    """The ``qp`` treatment's iteration (49) of ``guidance.tmpsp.solve_window`` in one call.

    ``U`` starts as ``u_init`` clipped to the box; each iteration is :func:`window_qp` and the
    QP (43) by DAQP (:func:`guidance.core.qp.solve`, ``settings`` its
    :data:`~guidance.core.qp.SETTINGS`), ``U <- U + dU`` brought onto the box within DAQP's
    tolerance (:func:`project_box`; further out stops with its status), until
    ``max |dU| < tolerance`` or ``max_iterations`` (>= 1). Returns ``(status, bad_value,
    exitflag, u, x, iterations, converged)``: a kernel status stops the iteration with
    ``exitflag`` 1, an infeasible QP with ``exitflag <= 0``; ``x`` is the last rollout.
    """
    n = u_init.shape[0]
    u = clip_box(u_init, u_min, u_max)
    x = np.empty((n + 1, 4))
    iterations = 0
    for it in range(1, max_iterations + 1):
        iterations = it
        st, bad, x, _, hess, grad, a, b = window_qp(
            tab, x1, u, beta, step_s, y_ref, q_bar, r_bar, u_min, u_max, rate_max,
            has_prev, alpha_prev, period_s,
        )  # fmt: skip
        if st != OK:
            return st, bad, 1, u, x, iterations, False
        du, flag = qp.solve(hess, grad, a, b, settings)
        if flag <= 0:
            return OK, 0.0, flag, u, x, iterations, False
        small = True
        for j in range(n):
            for c in range(2):
                d = du[2 * j + c]
                u[j, c] = u[j, c] + d
                small = small and abs(d) < tolerance  # as max |dU| < tol, NaN included
        st, bad = project_box(u, u_min, u_max, qp.BOX_TOL)
        if st != OK:
            return st, bad, 1, u, x, iterations, False
        if small:
            return OK, 0.0, 1, u, x, iterations, True
    return OK, 0.0, 1, u, x, iterations, False


@njit(cache=True)
def add_paper_penalty(hess, grad, u, u_min, u_max, rate_lim, sigma):
    """Add the unconditional penalties of (44) in the closed form (47)-(48) to ``hess, grad``.

    ``guidance.tmpsp._paper_penalty``'s numbers: its ``(s1 + s2) I + ((s3 + s4) P') P`` has the
    entries ``s1 + s2``, ``c``, ``2 c = c + c`` and ``-c`` (``c = s3 + s4``; every product by
    +-1 and every sum of at most two nonzero terms is exact, so BLAS's order does not matter),
    and ``P' v`` has ``v[k-1] - v[k]`` on the alpha columns. ``rate_lim`` is ``h`` times the
    alpha rate bound. In place; ``u`` (n, 2) is the unclipped window.
    """
    n = u.shape[0]
    s1, s2, s3, s4 = sigma[0], sigma[1], sigma[2], sigma[3]
    s12 = s1 + s2
    c = s3 + s4
    lin = np.empty(2 * n)  # the whole penalty term first, then added to grad, as numpy does
    for i in range(2 * n):
        uf = u[i // 2, i % 2]
        lin[i] = -s1 * (u_max[i % 2] - uf) + s2 * (uf - u_min[i % 2])
    if n >= 2:
        v = np.empty(n - 1)
        for r in range(n - 1):
            du_alpha = u[r + 1, 0] - u[r, 0]
            v[r] = -s3 * (rate_lim - du_alpha) + s4 * (rate_lim + du_alpha)
        for k in range(n):
            if k == 0:
                pv = -v[0]
            elif k == n - 1:
                pv = v[n - 2]
            else:
                pv = v[k - 1] - v[k]
            lin[2 * k] = lin[2 * k] + pv
    for i in range(2 * n):
        grad[i] = grad[i] + lin[i]
        for j in range(2 * n):
            pen = s12 if i == j else 0.0
            if i % 2 == 0 and j % 2 == 0 and n >= 2:
                k, m = i // 2, j // 2
                if k == m:
                    pen = pen + (c + c if 0 < k < n - 1 else c)
                elif k - m == 1 or m - k == 1:
                    pen = pen + -c
            hess[i, j] = hess[i, j] + pen


@njit(cache=True)
def window_solve_newton(
    tab,
    x1,
    u_init,
    beta,
    step_s,
    y_ref,
    q_bar,
    r_bar,
    u_min,
    u_max,
    rate_max,
    paper,
    sigma,
    max_iterations,
    tolerance,
):
    """The ``none`` / ``paper`` treatments' iteration (49) of ``guidance.tmpsp.solve_window``.

    ``U`` starts as ``u_init`` clipped to the box; each iteration is :func:`window_objective`
    (on the box-limited ``U`` for ``paper``), for ``paper`` :func:`add_paper_penalty`, the
    Newton step ``dU = H^-1 (-g)`` by numpy's own dgesv (:func:`guidance.core.lapack.solve`),
    for ``none`` ``dU <- clip(U + dU) - U``, then ``U <- U + dU``, until ``max |dU| <
    tolerance`` or ``max_iterations`` (>= 1). Returns ``(status, bad_value, info, u, x,
    iterations, converged)``: a kernel status or dgesv's ``info != 0`` (a singular H) stops the
    iteration; ``x`` is the last rollout.
    """
    n = u_init.shape[0]
    u = clip_box(u_init, u_min, u_max)
    x = np.empty((n + 1, 4))
    rate_lim = step_s * rate_max
    iterations = 0
    for it in range(1, max_iterations + 1):
        iterations = it
        u_fly = clip_box(u, u_min, u_max) if paper else u
        st, bad, x, _, hess, grad = window_objective(
            tab, x1, u_fly, beta, step_s, y_ref, q_bar, r_bar
        )
        if st != OK:
            return st, bad, 0, u, x, iterations, False
        if paper:
            add_paper_penalty(hess, grad, u, u_min, u_max, rate_lim, sigma)
        du, info = lapack.solve(hess, -grad)
        if info != 0:
            return OK, 0.0, info, u, x, iterations, False
        small = True
        for j in range(n):
            for c in range(2):
                d = du[2 * j + c]
                if not paper:  # np.clip(u + dU, lo, hi) - u
                    d = _clip(u[j, c] + d, u_min[c], u_max[c]) - u[j, c]
                u[j, c] = u[j, c] + d
                small = small and abs(d) < tolerance  # as max |dU| < tol, NaN included
        if small:
            return OK, 0.0, 0, u, x, iterations, True
    return OK, 0.0, 0, u, x, iterations, False


@njit(cache=True)
def window_inputs(t_s, offsets, half_step_s, ref_t, ref_x, ref_u, has_prev, prev_t, prev_du):
    """A window's reference and warm start at ``t_s`` (what ``guidance.laws.Tmpsp`` needs).

    Nodes ``t_s + offsets`` (Ny,); ``u_ref`` the reference control at the interval midpoints,
    ``y_ref`` its [h, v, gamma] at the nodes after the first, and the warm start ``u_ref`` plus
    the previous window's offset from its reference (``prev_du`` at nodes ``prev_t + offsets``)
    interpolated to the new nodes. Returns ``(u_ref (Ny-1, 2), y_ref (Ny-1, 3), u_init)``.
    """
    t_nodes = t_s + offsets
    u_ref = interp_columns(t_nodes[:-1] + half_step_s, ref_t, ref_u)
    y_ref = np.ascontiguousarray(interp_columns(t_nodes[1:], ref_t, ref_x)[:, :N_OUT])
    if has_prev:
        u_init = u_ref + interp_columns(t_nodes[:-1], prev_t + offsets[:-1], prev_du)
    else:
        u_init = u_ref.copy()
    return u_ref, y_ref, u_init


@njit(cache=True)
def command_qp(
    t_s,
    offsets,
    half_step_s,
    ref_t,
    ref_x,
    ref_u,
    has_prev_window,
    prev_t,
    prev_du,
    tab,
    x1,
    beta,
    step_s,
    q_bar,
    r_bar,
    u_min,
    u_max,
    rate_max,
    has_prev,
    alpha_prev,
    period_s,
    max_iterations,
    tolerance,
    settings,
):
    """One receding-horizon step of ``guidance.laws.Tmpsp`` with the plain ``qp`` treatment.

    :func:`window_inputs` then :func:`window_solve_qp`, and the window's offset from its
    reference ``U - u_ref`` (the next warm start). Returns ``(status, bad_value, exitflag, u, x,
    iterations, converged, du)``.
    """
    u_ref, y_ref, u_init = window_inputs(
        t_s, offsets, half_step_s, ref_t, ref_x, ref_u, has_prev_window, prev_t, prev_du
    )
    st, bad, flag, u, x, iterations, converged = window_solve_qp(
        tab, x1, u_init, beta, step_s, y_ref, q_bar, r_bar, u_min, u_max, rate_max, has_prev,
        alpha_prev, period_s, max_iterations, tolerance, settings,
    )  # fmt: skip
    return st, bad, flag, u, x, iterations, converged, u - u_ref


@njit(cache=True)
def command_newton(
    t_s,
    offsets,
    half_step_s,
    ref_t,
    ref_x,
    ref_u,
    has_prev_window,
    prev_t,
    prev_du,
    tab,
    x1,
    beta,
    step_s,
    q_bar,
    r_bar,
    u_min,
    u_max,
    rate_max,
    paper,
    sigma,
    max_iterations,
    tolerance,
):
    """One receding-horizon step of ``guidance.laws.Tmpsp`` with the ``none`` / ``paper`` treatment.

    :func:`window_inputs` then :func:`window_solve_newton`, and ``U - u_ref`` (the next warm
    start). Returns ``(status, bad_value, info, u, x, iterations, converged, du)``.
    """
    u_ref, y_ref, u_init = window_inputs(
        t_s, offsets, half_step_s, ref_t, ref_x, ref_u, has_prev_window, prev_t, prev_du
    )
    st, bad, info, u, x, iterations, converged = window_solve_newton(
        tab, x1, u_init, beta, step_s, y_ref, q_bar, r_bar, u_min, u_max, rate_max, paper,
        sigma, max_iterations, tolerance,
    )  # fmt: skip
    return st, bad, info, u, x, iterations, converged, u - u_ref
