"""Rolling contact on the elastic half-space (numba kernels).

The normal problem's conjugate-gradient steps (Polonsky & Keer; the FFT products are the
caller's). The tangential problem by block Gauss-Seidel (Kalker's ConvexGS, in SteadyGS's
unknowns and order: ``shared/reference/rolling-contact.md`` section 3). In steady rolling the slip of element
``I`` over one grid step is ``S_I = rigid_I + sum_J A(I - J) (p_J - p_(J+1))``, ``J + 1`` the
element ahead in +x: the symmetric influence matrix ``A`` acts on the tractions' differences
along the rolling direction. Iterating on those differences converges where iterating on the
tractions does not (the steady operator ``A (I - T)`` is not symmetric, and Gauss-Seidel on it
diverges in either direction of sweep). Each element in turn takes the traction its own conditions ask:
adhesion ``S_I = 0`` where that traction stays within the bound ``g_I``, else slip ``|p_I| =
g_I`` opposite to ``S_I``. The slips of all elements in contact are kept up to date after each
change. Adhesive changes are under-relaxed: on this operator (all influence coefficients
positive) Gauss-Seidel's full steps overshoot, and shorter ones converge in fewer sweeps.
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


@jit_borrowing
def _add_row(kernel_xx, kernel_xy, kernel_yy, offset, first, last, delta_x, delta_y, slip_x, slip_y):
    """``slip[j] += kernel[offset + j] . delta`` for ``first <= j < last``: one grid row's slips after a change."""
    if last <= first:
        return
    xx, xy, yy = kernel_xx[offset + first : offset + last], kernel_xy[offset + first : offset + last], \
        kernel_yy[offset + first : offset + last]  # fmt: skip
    row_x, row_y = slip_x[first:last], slip_y[first:last]
    for j in range(np.uint64(last - first)):  # unsigned: no negative-index test, so LLVM vectorises the loop
        row_x[j] += xx[j] * delta_x + xy[j] * delta_y
        row_y[j] += xy[j] * delta_x + yy[j] * delta_y


@jit_borrowing
def tangential_gauss_seidel(a_xx, a_xy, a_yy, rigid_x, rigid_y, bound, contact, steady, px, py, qx, qy, sx, sy,
                            stick, first, last, tolerance, max_sweeps, relaxation):  # fmt: skip
    """Solve the tangential problem; the tractions ``px``, ``py`` (mx, my) [Pa] start from 0.

    ``a_xx``, ``a_xy``, ``a_yy``: the influence coefficients over offsets ``-(m - 1) .. m - 1``
    (index ``[kx + mx - 1, ky + my - 1]``) [m Pa-1]; ``rigid_x``, ``rigid_y`` (mx, my): the rigid
    slip over one step [m]; ``bound`` (mx, my): ``mu p_n`` [Pa] (inf: no slip); ``contact``
    (n,) flat indices ``ix * my + iy`` of the elements in contact. ``steady``: rolling, the
    unknowns ``q`` (``qx``, ``qy``, work arrays) are the tractions' differences from the
    element ahead (``q = p(x) - p(x + dx)``, 0 beyond the leading edge), on which the slip
    ``S = rigid + A q`` depends through the symmetric ``A``; else a shift, ``q = p``. ``first``,
    ``last``: (mx,) int work arrays. Elements are visited from the leading edge (+x) back; each
    takes the ``q`` that its own conditions ask with the tractions ahead of it held: adhesion
    ``S = 0`` where the traction stays within the bound (the change towards it times
    ``relaxation``, 0 < relaxation <= 1, unless that leaves the traction beyond the bound),
    else slip. ``sx``, ``sy`` receive the slips [m], ``stick`` 1 where an element in contact
    adheres. Sweeps stop when the largest change of a traction in a sweep is within
    ``tolerance`` times the largest traction. Returns ``(sweeps, last change [Pa])``.
    """
    mx, my = px.shape
    cx, cy = mx - 1, my - 1  # offset 0 in the kernel arrays
    n = contact.size
    inside = stick  # marks the elements in contact first (then the adhering ones)
    for ix in range(mx):
        for iy in range(my):
            px[ix, iy] = py[ix, iy] = qx[ix, iy] = qy[ix, iy] = 0.0
            sx[ix, iy], sy[ix, iy] = rigid_x[ix, iy], rigid_y[ix, iy]
            inside[ix, iy] = 0
    for jx in range(mx):  # each row's span of elements in contact: first[jx] <= iy < last[jx]
        first[jx], last[jx] = my, 0
    for a in range(n):
        ix, iy = contact[a] // my, contact[a] % my
        inside[ix, iy] = 2
        first[ix], last[ix] = min(first[ix], iy), max(last[ix], iy + 1)
    self_x, self_y = a_xx[cx, cy], a_yy[cx, cy]  # a_xy is 0 at offset 0 (odd in both directions)
    change = math.inf
    sweeps = 0
    while sweeps < max_sweeps and change > 0.0:
        sweeps += 1
        change = largest = 0.0
        for iy in range(my):
            ahead_x = ahead_y = 0.0  # the traction of the element ahead (+x) in this row
            for ix in range(mx - 1, -1, -1):
                old_qx, old_qy = qx[ix, iy], qy[ix, iy]
                if inside[ix, iy] > 0:
                    # S = rest + A(0) p: rest, the slip without this element's own q, less A(0) times the p ahead
                    rest_x = sx[ix, iy] - self_x * (old_qx + ahead_x)
                    rest_y = sy[ix, iy] - self_y * (old_qy + ahead_y)
                    new_x, new_y = -rest_x / self_x, -rest_y / self_y  # adhesion: S = 0
                    g = bound[ix, iy]
                    if math.hypot(new_x, new_y) <= g:
                        inside[ix, iy] = 1
                        # relaxed: the old q's traction (with the p ahead as it is now) moved part of the way
                        relaxed_x = ahead_x + old_qx + relaxation * (new_x - ahead_x - old_qx)
                        relaxed_y = ahead_y + old_qy + relaxation * (new_y - ahead_y - old_qy)
                        if math.hypot(relaxed_x, relaxed_y) <= g:
                            new_x, new_y = relaxed_x, relaxed_y
                    else:
                        new_x, new_y = _slip_traction(rest_x, rest_y, self_x, self_y, g)
                        inside[ix, iy] = 2
                else:
                    new_x = new_y = 0.0
                change = max(change, abs(new_x - px[ix, iy]), abs(new_y - py[ix, iy]))
                largest = max(largest, math.hypot(new_x, new_y))
                px[ix, iy], py[ix, iy] = new_x, new_y
                if steady:
                    new_qx, new_qy = new_x - ahead_x, new_y - ahead_y
                    ahead_x, ahead_y = new_x, new_y
                else:
                    new_qx, new_qy = new_x, new_y
                delta_x, delta_y = new_qx - old_qx, new_qy - old_qy
                if delta_x == 0.0 and delta_y == 0.0:
                    continue
                qx[ix, iy], qy[ix, iy] = new_qx, new_qy
                for jx in range(mx):  # the slips in contact follow the change
                    _add_row(a_xx[cx + jx - ix], a_xy[cx + jx - ix], a_yy[cx + jx - ix], cy - iy, first[jx], last[jx],
                             delta_x, delta_y, sx[jx], sy[jx])  # fmt: skip
        if change <= tolerance * largest:
            break
    for ix in range(mx):
        for iy in range(my):
            stick[ix, iy] = 1 if inside[ix, iy] == 1 else 0
    return sweeps, change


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
