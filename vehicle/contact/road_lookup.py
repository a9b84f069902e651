"""The road under a wheel: heightfield patches bilinear on the base plane (``road_height``),
and the enveloping contact of N radial springs on the lower arc (``enveloping_contact``).
The physics: vehicle.contact (items 1-2); where each contact model is valid: vehicle.enveloping.
"""
from __future__ import annotations

import math

import numpy as np

from vehicle._jit import jit
from vehicle.contact.layout import *  # noqa: F401,F403  (the table layout's names)


@jit
def _patch_height(fw, b, x, y):
    """Bilinear height and gradient of the patch whose row starts at fw[b], at (x, y):
    (inside, h, dh/dx, dh/dy)."""
    nx = int(fw[b + 4])
    ny = int(fw[b + 5])
    fx = (x - fw[b]) / fw[b + 2]
    fy = (y - fw[b + 1]) / fw[b + 3]
    if not (fx >= 0.0 and fy >= 0.0 and fx < nx - 1 and fy < ny - 1):
        return False, 0.0, 0.0, 0.0
    i = int(fx)
    j = int(fy)
    tx = fx - i
    ty = fy - j
    off = int(fw[b + 6]) + j * nx + i
    h00 = fw[off]
    h01 = fw[off + 1]
    h10 = fw[off + nx]
    h11 = fw[off + nx + 1]
    h = h00 * (1 - tx) * (1 - ty) + h01 * tx * (1 - ty) + h10 * (1 - tx) * ty + h11 * tx * ty
    gx = ((h01 - h00) * (1 - ty) + (h11 - h10) * ty) / fw[b + 2]
    gy = ((h10 - h00) * (1 - tx) + (h11 - h01) * tx) / fw[b + 3]
    return True, h, gx, gy


@jit
def road_height(fw, ro, x, y):
    """Road height and unit normal at (x, y): returns (h, nx, ny, nz). The plane, plus the
    first feature patch holding (x, y), plus the rough-road tile under x."""
    h = fw[ro + RD_GRADE] * x
    gx = fw[ro + RD_GRADE]
    gy = 0.0
    npatch = int(fw[ro + RD_NPATCH])
    rt = ro + 3 + npatch * NRP
    ntile = int(fw[rt + RT_N])
    for k in range(npatch - ntile):
        inside, dh, dgx, dgy = _patch_height(fw, ro + 3 + k * NRP, x, y)
        if inside:
            h += dh
            gx += dgx
            gy += dgy
            break
    if ntile > 0:
        u = (x - fw[rt + RT_X0]) / fw[rt + RT_LENGTH]
        if u >= 0.0 and u < ntile:
            inside, dh, dgx, dgy = _patch_height(
                fw, ro + 3 + (int(fw[rt + RT_FIRST]) + int(u)) * NRP, x, y)
            if inside:
                h += dh
                gx += dgx
                gy += dgy
    inv = 1.0 / math.sqrt(gx * gx + gy * gy + 1.0)
    return h, -gx * inv, -gy * inv, inv


@jit
def _ray_gap(fw, ro, cx, cy, cz, rx, ry, rz, s):
    """Height of the point c + s r above the road (negative: inside the road)."""
    px = cx + s * rx
    py = cy + s * ry
    h, _nx, _ny, _nz = road_height(fw, ro, px, py)
    return cz + s * rz - h


@jit
def enveloping_contact(fw, ro, cx, cy, cz, ax, ay, az, r0, npts, thmax, kr, kz):
    """Multi-point (radial-spring) contact: ``npts`` radial springs of stiffness ``kr`` on
    the lower arc of the wheel (angles -thmax..thmax about the downward radius, in the wheel
    plane), each compressed by the road where its ray from the wheel centre first meets it
    (the first crossing of the road surface, found by bisection along the ray: a spring
    against a step's face is shortened to the face, not to the step's top). Each pushes the
    centre back along its ray, so the resultant of the springs on a step's edge points along
    the line from the edge to the wheel centre. Returns the equivalent deflection |F| / kz,
    the force direction F / |F| (the effective road normal) and the contact point (the
    springs' deformed tips weighted by their forces): (defl, nx, ny, nz, px, py, pz);
    defl < 0 when no spring touches.
    """
    # forward f = a x z (normalised), wheel-plane up = f x a
    fx = ay
    fy = -ax
    fl = math.sqrt(fx * fx + fy * fy)
    fx /= fl
    fy /= fl
    fz = 0.0
    upx = fy * az - fz * ay
    upy = fz * ax - fx * az
    upz = fx * ay - fy * ax
    sx = 0.0
    sy = 0.0
    sz = 0.0
    wsum = 0.0
    qx = 0.0
    qy = 0.0
    qz = 0.0
    for j in range(npts):
        th = -thmax + 2.0 * thmax * j / (npts - 1)
        st = math.sin(th)
        ct = math.cos(th)
        rx = st * fx - ct * upx
        ry = st * fy - ct * upy
        rz = st * fz - ct * upz
        if _ray_gap(fw, ro, cx, cy, cz, rx, ry, rz, r0) >= 0.0:
            continue                      # the spring's tip is clear of the road
        lo = 0.0
        hi = r0
        if _ray_gap(fw, ro, cx, cy, cz, rx, ry, rz, 0.0) > 0.0:
            for _ in range(ENVELOPING_BISECTIONS):
                mid = 0.5 * (lo + hi)
                if _ray_gap(fw, ro, cx, cy, cz, rx, ry, rz, mid) > 0.0:
                    lo = mid
                else:
                    hi = mid
        else:
            hi = 0.0                      # the centre itself below the road: fully pressed
        d = r0 - hi
        f = kr * d
        sx -= f * rx
        sy -= f * ry
        sz -= f * rz
        wsum += f
        qx += f * (cx + hi * rx)
        qy += f * (cy + hi * ry)
        qz += f * (cz + hi * rz)
    if wsum <= 0.0:
        return -1.0, 0.0, 0.0, 1.0, cx - r0 * upx, cy - r0 * upy, cz - r0 * upz
    fm = math.sqrt(sx * sx + sy * sy + sz * sz)
    return fm / kz, sx / fm, sy / fm, sz / fm, qx / wsum, qy / wsum, qz / wsum


def radial_spring_rate(r0: float, kz: float, deflection: float, npts: int,
                       thmax: float) -> float:
    """Per-spring stiffness so that on a flat road the springs carry kz * deflection at the
    static deflection (a secant match of the single-point tyre's radial stiffness): spring
    j at angle theta_j is compressed by r0 - (r0 - deflection) / cos(theta_j) and pushes
    up with cos(theta_j) of its force."""
    th = np.linspace(-thmax, thmax, npts)
    d = np.maximum(0.0, r0 - (r0 - deflection) / np.cos(th))
    up = float(np.sum(d * np.cos(th)))
    if up <= 0.0:
        raise ValueError(f"{npts} contact points over +-{thmax} rad: none touches the road at "
                         f"the static deflection {deflection * 1000:.1f} mm; use more points")
    return kz * deflection / up
