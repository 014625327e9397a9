# -*- coding: utf-8 -*-
"""The YADE peers' common scene: an engine packing in a periodic cell with the benchmark's law.

CohFrictMat + Ip2_CohFrictMat_CohFrictMat_CohFrictPhys + Law2_ScGeom6D_CohFrictPhys_CohesionMoment
(see yade_shear.py for the mapping to the engine's Table 1 springs); imported inside YADE only.
"""
import math

import peerlib as pl

from yade import (Bo1_Sphere_Aabb, CohFrictMat, ForceResetter, Ig2_Sphere_Sphere_ScGeom6D,
                  InsertionSortCollider, InteractionLoop, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
                  Law2_ScGeom6D_CohFrictPhys_CohesionMoment, Matrix3, O, Vector3, utils)


def load_table1_packing(path, mu):
    """Reads PACKING into O (periodic cell, spheres of the Table 1 material with constant mu);
    returns (H, spheres) after the peers' cell normalisation."""
    H, spheres = pl.read_packing(path)
    # same cell normalisation as the LAMMPS peer (no-op for a box): upper-triangular,
    # reduced tilts -- YADE's periodic collider misses contacts in strongly skewed cells
    H, spheres, _ = pl.normalize_cell(H, spheres)
    O.periodic = True
    O.cell.hSize = Matrix3(*[H[i][j] for i in range(3) for j in range(3)])
    mat = O.materials.append(CohFrictMat(
        young=pl.EC, poisson=pl.ALPHA_T, frictionAngle=math.atan(mu), density=pl.DENSITY,
        isCohesive=False, normalCohesion=0, shearCohesion=0, fragile=True,
        momentRotationLaw=True, alphaKr=pl.ALPHA_R, alphaKtw=0.0, etaRoll=pl.ETA_R, etaTwist=-1,
        label='grain'))
    O.bodies.append([utils.sphere(Vector3(x, y, z), r, material=mat) for (x, y, z, r) in spheres])
    return H, spheres


def contact_engines(rmin, verlet=0.5):
    """The first engines of every peer's scene: force reset, the collider (Verlet skin `verlet`
    times the smallest radius; labelled `collider`, so a script reads its numAction) and the
    benchmark's law in its incremental form."""
    return [ForceResetter(),
            InsertionSortCollider([Bo1_Sphere_Aabb()], verletDist=verlet * rmin, label='collider'),
            InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D()],
                            [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys()],
                            [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(
                                useIncrementalForm=True, always_use_moment_law=True)])]


def friction_eq4(radius, mu_min=pl.MU_MIN, mu_max=pl.MU_MAX, sigma_ref=pl.SIGMA_REF):
    """Eq. 4 on every real contact: mu = mu_min + (mu_max - mu_min) / (sigma_c / sigma_c^R + 1),
    with sigma_c = |Fn| / (pi R_mean^2) (Eq. 5) and R_mean = 2 R1 R2 / (R1 + R2) (Eq. 6), as
    vsl's contact law. YADE's Law2 caps |Fs| at Fn tan(phi) of the interaction, so tan(phi) is
    set; a caller runs this every few steps (vsl evaluates it every step). `radius`: the bodies'
    radii by id."""
    dmu, k = mu_max - mu_min, 1.0 / (math.pi * sigma_ref)
    for i in O.interactions:
        if not i.isReal:
            continue
        r1, r2 = radius[i.id1], radius[i.id2]
        rm = 2 * r1 * r2 / (r1 + r2)
        i.phys.tangensOfFrictionAngle = mu_min + dmu / (
            i.phys.normalForce.norm() * k / (rm * rm) + 1)
