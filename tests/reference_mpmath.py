"""Independent high-precision reference for the boundary quantities (tests only).

Re-derives the vertex positions, cell ratio and boundary area of one family member with
mpmath (the tests use 40 significant digits) and mpmath's own tanh-sinh quadrature (which
handles the endpoint singularities without substitutions), sharing no code with
``phasefit``. It does share formulas: the closed-form root of docs/DESIGN.md §4, the boundary-area
formula of docs/DESIGN.md §6.3 and the split of the paths at ω0. So it checks phasefit's graded
Gauss-Legendre quadrature, its cancellation-free evaluation of R and its rounding, not those
formulas (which tests/accuracy/test_quadrature.py checks by other routes).
"""

import mpmath as mp


def reference_member(n, omega0, dps=30):
    """Return dict with c_over_a, z_a, x_b, y_c, y_d, y_e, area_piece at ``dps`` digits."""
    with mp.workdps(dps):
        w0 = mp.mpf(omega0) ** (n // 2)
        gam = (w0 ** 2 + 1) ** 2 / w0 ** 2
        sg = mp.sqrt(gam)
        g13 = mp.cbrt(gam)

        def R(om, k):
            w = om ** (n // 2)
            xi = (w + 1 / w) / sg
            ph = mp.acos(xi)
            return 2 * mp.sin((mp.pi + ph + 2 * mp.pi * k) / 3) / mp.sin(ph) / (g13 * om ** 2)

        def phi_vec(om, k):
            r = R(om, k)
            return [(1 - om ** 2) * r, 1j * (1 + om ** 2) * r, 2 * om * r]

        def integral(path, dpath, pts, k):
            out = []
            for j in range(3):
                out.append(mp.quad(lambda s: phi_vec(path(s), k)[j] * dpath(s), pts))
            return out

        def length(path, dpath, pts, k):
            return mp.quad(lambda s: (1 + abs(path(s)) ** 2) * abs(R(path(s), k))
                           * abs(dpath(s)), pts)

        tc, te = 2 * mp.pi / n, 3 * mp.pi / n
        es = mp.expj(tc)
        om0 = mp.mpf(omega0)
        radial = sorted({mp.mpf(0), om0 / 2, om0, min(2 * om0, mp.mpf(1)), mp.mpf(1)})
        gab = integral(lambda t: t, lambda t: 1, radial, 1)
        gbc = integral(lambda th: mp.expj(th), lambda th: 1j * mp.expj(th),
                       [0, tc - (1 - om0), tc] if 1 - om0 < tc else [0, tc], 1)
        slit = [om0, (om0 + 1) / 2, 1]
        g_cf = integral(lambda t: es * t, lambda t: -es, slit, 1)    # C -> F, t decreasing
        g_fd = integral(lambda t: es * t, lambda t: es, slit, 0)     # F -> D
        de_pts = [tc, tc + (1 - om0), te] if 1 - om0 < te - tc else [tc, te]
        gde = integral(lambda th: mp.expj(th), lambda th: 1j * mp.expj(th), de_pts, 0)

        z_a = -mp.re(gab[2])
        pos = lambda *gs: [mp.re(sum(g[j] for g in gs)) + (z_a if j == 2 else 0) for j in range(3)]
        A = [0, 0, z_a]
        B = pos(gab)
        C = pos(gab, gbc)
        D = pos(gab, gbc, g_cf, g_fd)
        E = pos(gab, gbc, g_cf, g_fd, gde)
        if n == 4:
            a = -2 * C[0]
            ords = (-2 * B[0] / a, 2 * C[1] / a, 2 * D[1] / a, -2 * E[0] / a)
            d_cd = a / 2
        else:
            a = 2 * (C[1] - mp.sqrt(3) * C[0])
            ords = (-2 * mp.sqrt(3) * B[0] / a, 2 * C[1] / a, 2 * D[1] / a, 2 * E[1] / a)
            d_cd = a / 4
        c = 2 * D[2]
        l_cd = (length(lambda t: es * t, lambda t: es, slit, 1)
                + length(lambda t: es * t, lambda t: es, slit, 0))
        l_de = length(lambda th: mp.expj(th), lambda th: 1j * mp.expj(th), de_pts, 0)
        area = (d_cd * l_cd + c / 2 * l_de) / 2
        values = dict(c_over_a=c / a, z_a=2 * A[2] / c, x_b=ords[0], y_c=ords[1], y_d=ords[2],
                      y_e=ords[3], area_piece=area / a ** 2)
        return {k: float(v) for k, v in values.items()}
