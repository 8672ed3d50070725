"""Rolling contact on the elastic half-space (numba kernels).

The normal problem's conjugate-gradient steps (Polonsky & Keer; the FFT products are the
caller's). The tangential problem by block Gauss-Seidel (Kalker's ConvexGS, in SteadyGS's
unknowns and order: ``shared/reference/rolling-contact.md`` section 3). In steady rolling the
slip of element ``I`` over one grid step is ``S_I = rigid_I + sum_J A(I - J) (p_J - p_(J+1))``,
``J + 1`` the element ahead in +x: the symmetric influence matrix ``A`` acts on the tractions'
differences along the rolling direction. Iterating on those differences converges where
iterating on the tractions does not (the steady operator ``A (I - T)`` is not symmetric, and
Gauss-Seidel on it diverges in either direction of sweep). Each element in turn takes the
traction its own conditions ask: adhesion ``S_I = 0`` where that traction stays within the
bound ``g_I``, else slip ``|p_I| = g_I`` opposite to ``S_I``. The slips follow the changes in
blocks of consecutive elements along x, each element taking those of its block's earlier ones
directly: the result is Gauss-Seidel's, while the contact is passed over once per block (that
pass is a sweep's cost, four multiply-adds per pair of elements). The pass covers either every
line of the contact or, when the caller recomputes all slips by FFT before each sweep, only
the lines the sweep has still to visit (``causal``: half the work). Adhesive changes are
under-relaxed: on this operator (all influence coefficients positive) Gauss-Seidel's full
steps overshoot, and shorter ones converge in fewer sweeps.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit_borrowing


@jit_borrowing
def _slip_traction(rest_x, rest_y, self_x, self_y, bound):
    """The traction of |p| = bound opposite to the slip ``S = rest + (self_x p_x, self_y p_y)``.

    ``S = -lambda p / |p|`` with lambda >= 0 gives ``p_x = -bound rest_x / (lambda + bound
    self_x)`` and alike in y; lambda is the root of ``|p| = bound``, where the convex decreasing
    ``|p|^2 / bound^2 - 1`` of lambda crosses 0. The root lies within ``|rest| - bound
    self_max`` and ``|rest| - bound self_min``: Newton from the lower end (or 0) climbs to it
    monotonically, in a few steps.
    """
    norm = math.hypot(rest_x, rest_y)
    if self_x == self_y:  # isotropic: closed form
        return -bound * rest_x / norm, -bound * rest_y / norm
    lam = max(0.0, norm - bound * max(self_x, self_y))
    for _ in range(50):
        qx, qy = bound * self_x + lam, bound * self_y + lam
        f = (rest_x / qx) ** 2 + (rest_y / qy) ** 2 - 1.0
        slope = -2.0 * (rest_x**2 / qx**3 + rest_y**2 / qy**3)
        step = f / slope
        lam -= step
        if abs(step) <= 1e-14 * (lam + bound * (self_x + self_y)):
            break
    qx, qy = bound * self_x + lam, bound * self_y + lam
    px, py = -bound * rest_x / qx, -bound * rest_y / qy
    scale = bound / math.hypot(px, py)  # |p| = bound to the last digit
    return px * scale, py * scale


#: Changes of consecutive elements along x whose slips are applied together, in one pass over
#: the contact: Gauss-Seidel's arithmetic, a quarter of the passes.
BLOCK = 4


@jit_borrowing
def _add_block(a_xx, a_xy, a_yy, iy, source_x, delta_x, delta_y, first, last, slip_x, slip_y, causal):
    """``slip[jy, jx] += sum_m A(jx - source_x[m], jy - iy) . delta[m]`` on the lines in contact.

    Arrays indexed ``[y, x]`` (:func:`tangential_sweep`). The changed elements ``(source_x[m],
    iy)``, their changes ``delta`` [Pa]; unused slots carry a zero change. ``causal``: only
    line ``iy`` and those after it (the sweep visits them later; the lines before take every
    change of the sweep at the next one's start), else all. ``first``, ``last``: each line's
    span of elements in contact. The kernels are indexed flat and unsigned: no slices to build
    per line, and no negative-index test, so LLVM vectorises the loop.
    """
    my, mx = slip_x.shape
    width = a_xx.shape[1]
    flat_xx, flat_xy, flat_yy = a_xx.reshape(a_xx.size), a_xy.reshape(a_xy.size), a_yy.reshape(a_yy.size)
    d0x, d1x, d2x, d3x = delta_x[0], delta_x[1], delta_x[2], delta_x[3]
    d0y, d1y, d2y, d3y = delta_y[0], delta_y[1], delta_y[2], delta_y[3]
    for jy in range(iy if causal else 0, my):
        lo, hi = first[jy], last[jy]
        if hi <= lo:
            continue
        line = (my - 1 + jy - iy) * width + mx - 1 + lo  # offset (lo, jy - iy) less the source's x
        k0, k1 = np.uint64(line - source_x[0]), np.uint64(line - source_x[1])
        k2, k3 = np.uint64(line - source_x[2]), np.uint64(line - source_x[3])
        line_x, line_y = slip_x[jy, lo:hi], slip_y[jy, lo:hi]
        for j in range(np.uint64(hi - lo)):
            xx0, xy0, yy0 = flat_xx[k0 + j], flat_xy[k0 + j], flat_yy[k0 + j]
            xx1, xy1, yy1 = flat_xx[k1 + j], flat_xy[k1 + j], flat_yy[k1 + j]
            xx2, xy2, yy2 = flat_xx[k2 + j], flat_xy[k2 + j], flat_yy[k2 + j]
            xx3, xy3, yy3 = flat_xx[k3 + j], flat_xy[k3 + j], flat_yy[k3 + j]
            near_x = (xx0 * d0x + xy0 * d0y) + (xx1 * d1x + xy1 * d1y)  # a tree of sums: short dependency chains
            far_x = (xx2 * d2x + xy2 * d2y) + (xx3 * d3x + xy3 * d3y)
            near_y = (xy0 * d0x + yy0 * d0y) + (xy1 * d1x + yy1 * d1y)
            far_y = (xy2 * d2x + yy2 * d2y) + (xy3 * d3x + yy3 * d3y)
            line_x[j] += near_x + far_x
            line_y[j] += near_y + far_y


@jit_borrowing
def tangential_sweep(a_xx, a_xy, a_yy, bound, state, steady, px, py, qx, qy, sx, sy, first, last, source_x,
                     delta_x, delta_y, relaxation, causal):  # fmt: skip
    """One Gauss-Seidel sweep of the tangential problem over the elements in contact.

    Every array is indexed ``[y, x]`` (the grid transposed: a line of constant y is
    contiguous). ``a_xx``, ``a_xy``, ``a_yy`` (2 my - 1, 2 mx - 1): the influence coefficients
    of offset ``(kx, ky)`` at ``[ky + my - 1, kx + mx - 1]`` [m Pa-1]; ``bound``: ``mu p_n``
    [Pa] (inf: no slip); ``state`` int: 0 out of contact, else 1 (adhesion) or 2 (slip), which
    the sweep updates. ``steady``: rolling, the unknowns ``q`` (``qx``, ``qy``) are the
    tractions' differences from the element ahead (``q = p(x) - p(x + dx)``, 0 beyond the
    leading edge), on which the slip ``S = rigid + A q`` depends through the symmetric ``A``;
    else a shift, ``q = p``. ``px``, ``py`` [Pa], ``qx``, ``qy``: the last sweep's, updated.
    ``sx``, ``sy``: on entry the slips ``rigid + A q`` of the current ``q`` [m]; the sweep
    keeps them current, all or (``causal``) those of the elements it has still to visit.
    ``first``, ``last``: (my,) each line's span of elements in contact; ``source_x``,
    ``delta_x``, ``delta_y`` (BLOCK,): work arrays.

    Lines are visited along +y, each from the leading edge (+x) back; each element takes the
    ``q`` that its own conditions ask with the tractions ahead of it held: adhesion ``S = 0``
    where the traction stays within the bound (the change towards it times ``relaxation``, 0 <
    relaxation <= 1, unless that leaves the traction beyond the bound), else slip. Returns
    ``(change, largest)``: the largest change of a traction in the sweep and the largest
    traction [Pa].
    """
    my, mx = px.shape
    cy, cx = my - 1, mx - 1  # offset 0 in the kernel arrays
    self_x, self_y = a_xx[cy, cx], a_yy[cy, cx]  # a_xy is 0 at offset 0 (odd in both directions)
    change = largest = 0.0
    for iy in range(my):
        ahead_x = ahead_y = 0.0  # the traction of the element ahead (+x) on this line
        pending = 0  # changes on this line not yet applied to the slips
        for ix in range(mx - 1, -1, -1):
            old_qx, old_qy = qx[iy, ix], qy[iy, ix]
            if state[iy, ix] > 0:
                slip_x, slip_y = sx[iy, ix], sy[iy, ix]
                for m in range(pending):  # the pending changes' slips here (offset (ix - ix_m, 0))
                    k = cx + ix - source_x[m]
                    slip_x += a_xx[cy, k] * delta_x[m] + a_xy[cy, k] * delta_y[m]
                    slip_y += a_xy[cy, k] * delta_x[m] + a_yy[cy, k] * delta_y[m]
                # S = rest + A(0) p: rest, the slip without this element's own q, less A(0) times the p ahead
                rest_x = slip_x - self_x * (old_qx + ahead_x)
                rest_y = slip_y - self_y * (old_qy + ahead_y)
                new_x, new_y = -rest_x / self_x, -rest_y / self_y  # adhesion: S = 0
                g = bound[iy, ix]
                if math.hypot(new_x, new_y) <= g:
                    state[iy, ix] = 1
                    # relaxed: the old q's traction (with the p ahead as it is now) moved part of the way
                    relaxed_x = ahead_x + old_qx + relaxation * (new_x - ahead_x - old_qx)
                    relaxed_y = ahead_y + old_qy + relaxation * (new_y - ahead_y - old_qy)
                    if math.hypot(relaxed_x, relaxed_y) <= g:
                        new_x, new_y = relaxed_x, relaxed_y
                else:
                    new_x, new_y = _slip_traction(rest_x, rest_y, self_x, self_y, g)
                    state[iy, ix] = 2
            else:
                new_x = new_y = 0.0
            change = max(change, abs(new_x - px[iy, ix]), abs(new_y - py[iy, ix]))
            largest = max(largest, math.hypot(new_x, new_y))
            px[iy, ix], py[iy, ix] = new_x, new_y
            if steady:
                new_qx, new_qy = new_x - ahead_x, new_y - ahead_y
                ahead_x, ahead_y = new_x, new_y
            else:
                new_qx, new_qy = new_x, new_y
            if new_qx == old_qx and new_qy == old_qy:
                continue
            source_x[pending], delta_x[pending], delta_y[pending] = ix, new_qx - old_qx, new_qy - old_qy
            qx[iy, ix], qy[iy, ix] = new_qx, new_qy
            pending += 1
            if pending == BLOCK:  # the slips still to be visited follow the block's changes
                _add_block(a_xx, a_xy, a_yy, iy, source_x, delta_x, delta_y, first, last, sx, sy, causal)
                pending = 0
        if pending > 0:
            for m in range(pending, BLOCK):
                source_x[m], delta_x[m], delta_y[m] = source_x[0], 0.0, 0.0
            _add_block(a_xx, a_xy, a_yy, iy, source_x, delta_x, delta_y, first, last, sx, sy, causal)
    return change, largest


@jit_borrowing
def conjugate_direction(pressure, displacement, gap, residual, direction, previous_norm, conjugate):
    """The normal problem's residual and search direction (Polonsky & Keer) on the elements in contact (``p > 0``).

    ``residual = displacement + gap - approach`` on every element, the approach [m] the mean of
    ``displacement + gap`` over the contact; ``direction = residual + (norm / previous_norm)
    direction`` on the contact (``conjugate``; else the residual), 0 elsewhere. All (mx, my)
    [m], the pressures [Pa]. Returns the sum of the residual squared over the contact [m2].
    """
    mx, my = pressure.shape
    total, count = 0.0, 0
    for i in range(mx):
        for j in range(my):
            if pressure[i, j] > 0.0:
                total += displacement[i, j] + gap[i, j]
                count += 1
    approach = total / count
    norm = 0.0
    for i in range(mx):
        for j in range(my):
            residual[i, j] = displacement[i, j] + gap[i, j] - approach
            if pressure[i, j] > 0.0:
                norm += residual[i, j] ** 2
    factor = norm / previous_norm if conjugate else 0.0
    for i in range(mx):
        for j in range(my):
            direction[i, j] = residual[i, j] + factor * direction[i, j] if pressure[i, j] > 0.0 else 0.0
    return norm


@jit_borrowing
def _stepped_pressure(pressure, stepped, residual, step):
    """An element's pressure after a step: ``stepped`` clipped at 0 in contact, ``-step residual`` if it overlaps."""
    if pressure > 0.0:
        return max(stepped, 0.0)
    return -step * residual if residual < 0.0 else 0.0


@jit_borrowing
def conjugate_step(kernel, pressure, residual, direction, response, displacement, mean_pressure, changed, changes):
    """The normal problem's step along ``direction`` (Polonsky & Keer); the pressures [Pa] and displacements [m] follow.

    ``response`` (mx, my): the displacements of ``direction`` [m]. On the contact (``p > 0``)
    ``p -= step direction`` with ``step = sum(r d) / sum((response - mean) d)``, clipped at 0;
    elements out of contact that overlap (``residual < 0``) are admitted with ``p = -step r``;
    then all pressures are scaled to the mean ``mean_pressure`` [Pa] over the grid (load over
    grid area). ``displacement``, that of the pressures on entry, becomes that of the new ones:
    less the step times ``response``, plus the columns of ``kernel`` (the influence
    coefficients, offset ``(kx, ky)`` at ``[kx + mx, ky + my - 1]``) [m Pa-1] of the elements
    clipped or admitted times their change, all scaled; directly if there are at most
    ``changed.size`` such elements (``changed``, ``changes``: int and float work arrays).
    Returns ``(admitted, exact, change)``: whether any element was admitted, whether
    ``displacement`` is exact (else the caller recomputes it), and the sum of the pressures'
    changes over their sum [1].
    """
    mx, my = pressure.shape
    mean_response, count = 0.0, 0
    for i in range(mx):
        for j in range(my):
            if pressure[i, j] > 0.0:
                mean_response += response[i, j]
                count += 1
    mean_response /= count
    along = curvature = 0.0
    for i in range(mx):
        for j in range(my):
            if pressure[i, j] > 0.0:
                along += residual[i, j] * direction[i, j]
                curvature += (response[i, j] - mean_response) * direction[i, j]
    step = along / curvature if curvature > 0.0 else 0.0
    admitted, listed, total = False, 0, 0.0
    for i in range(mx):
        for j in range(my):
            stepped = pressure[i, j] - step * direction[i, j]  # 0 - 0 out of contact
            new = _stepped_pressure(pressure[i, j], stepped, residual[i, j], step)
            admitted |= pressure[i, j] == 0.0 and residual[i, j] < 0.0
            if new != stepped:
                if listed < changed.size:
                    changed[listed], changes[listed] = i * my + j, new - stepped
                listed += 1
            total += new
    scale = mean_pressure * mx * my / total
    change = 0.0
    for i in range(mx):  # the new pressures again, scaled (a kernel allocates no array to keep them in)
        for j in range(my):
            stepped = pressure[i, j] - step * direction[i, j]
            new = scale * _stepped_pressure(pressure[i, j], stepped, residual[i, j], step)
            change += abs(new - pressure[i, j])
            pressure[i, j] = new
            displacement[i, j] = scale * (displacement[i, j] - step * response[i, j])
    exact = listed <= changed.size
    if exact:
        for a in range(listed):
            ci, cj, amount = changed[a] // my, changed[a] % my, scale * changes[a]
            for i in range(mx):
                column = kernel[i - ci + mx]
                for j in range(my):
                    displacement[i, j] += amount * column[j - cj + my - 1]
    return admitted, exact, change / (mean_pressure * mx * my)
