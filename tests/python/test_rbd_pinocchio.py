"""osid-rbd against Pinocchio (the oracle), on hrp2c, TALOS (talos_reduced) and Romeo (romeo.urdf,
nv = 61) from example-robot-data.

Each robot: N_SAMPLES random (q, v, a, tau, f_ext) samples, every algorithm, every Jacobian
convention. Tolerance: TOL = 1e-9 relative, i.e. max|osid - pin| <= TOL * max(1, max|pin|) for
each matrix (elementwise, scaled by the matrix's largest entry) and ||osid - pin|| <= TOL *
max(1, ||pin||) for each vector.
"""
import numpy as np
import pinocchio as pin
import pytest

import osid
from conftest import robot_paths

N_SAMPLES = 200
TOL = 1e-9
ROBOTS = robot_paths()


def close_mat(a, b, what):
    scale = max(1.0, float(np.abs(b).max()))
    err = float(np.abs(a - b).max())
    assert err <= TOL * scale, f"{what}: max abs error {err:.3e} > {TOL:.0e} * {scale:.3e}"


def close_vec(a, b, what):
    scale = max(1.0, float(np.linalg.norm(b)))
    err = float(np.linalg.norm(a - b))
    assert err <= TOL * scale, f"{what}: error norm {err:.3e} > {TOL:.0e} * {scale:.3e}"


def full(m):
    return np.triu(m) + np.triu(m, 1).T


@pytest.fixture(scope="module", params=ROBOTS, ids=[r[0] for r in ROBOTS])
def robot(request):
    name, path, dirs = request.param
    pm = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    om = osid.Model.from_urdf(path, free_flyer=True, package_dirs=dirs, allow_massless=(name == "romeo"))
    return name, pm, om


def test_robot_set_is_complete():
    names = [r[0] for r in ROBOTS]
    assert names == ["hrp2c", "talos", "romeo"], "example-robot-data missing: TALOS and Romeo must be compared"


def test_model_structure(robot):
    name, pm, om = robot
    assert (om.nq, om.nv, om.njoints) == (pm.nq, pm.nv, pm.njoints)
    assert om.names == list(pm.names)
    assert om.frame_names == [f.name for f in pm.frames]
    assert om.parents == list(pm.parents)
    assert om.idx_q == list(pm.idx_qs) and om.idx_v == list(pm.idx_vs)
    if name == "romeo":
        assert om.nv == 61
    # Joint limits (the free-flyer's are conventions of each library and not compared).
    np.testing.assert_array_equal(om.lower_position_limit[7:], pm.lowerPositionLimit[7:])
    np.testing.assert_array_equal(om.upper_position_limit[7:], pm.upperPositionLimit[7:])
    np.testing.assert_array_equal(om.velocity_limit[6:], pm.velocityLimit[6:])
    np.testing.assert_array_equal(om.effort_limit[6:], pm.effortLimit[6:])
    for i in range(1, pm.njoints):
        m, c, inertia = om.inertia(i)
        y = pm.inertias[i]
        assert abs(m - y.mass) <= TOL * max(1.0, y.mass)
        close_vec(c, y.lever, f"lever {i}")
        close_mat(inertia, y.inertia, f"inertia {i}")
    assert abs(om.mass - sum(y.mass for y in pm.inertias)) < 1e-9


def samples(om, seed):
    rng = np.random.default_rng(seed)
    for k in range(N_SAMPLES):
        q = osid.random_configuration(om, seed=seed * 100000 + k)
        yield k, q, rng.normal(size=om.nv), rng.normal(size=om.nv), rng.normal(size=om.nv), rng.normal(size=(om.njoints, 6))


def test_dynamics(robot):
    name, pm, om = robot
    pd, od = pm.createData(), om.create_data()
    for k, q, v, a, tau, fext in samples(om, 1):
        ctx = f"{name} sample {k}"
        fp = pin.StdVec_Force()
        for i in range(om.njoints):
            fp.append(pin.Force(fext[i]))
        close_vec(osid.rnea(om, od, q, v, a), pin.rnea(pm, pd, q, v, a), f"rnea {ctx}")
        close_vec(osid.rnea(om, od, q, v, a, fext), pin.rnea(pm, pd, q, v, a, fp), f"rnea f_ext {ctx}")
        close_mat(osid.crba(om, od, q), full(pin.crba(pm, pd, q)), f"crba {ctx}")
        close_vec(osid.nonlinear_effects(om, od, q, v), pin.nonLinearEffects(pm, pd, q, v), f"nle {ctx}")
        close_vec(osid.gravity(om, od, q), pin.computeGeneralizedGravity(pm, pd, q), f"gravity {ctx}")
        if name != "romeo":  # Romeo's massless fingers make M singular: see test_romeo_aba_with_armature
            close_vec(osid.aba(om, od, q, v, tau), pin.aba(pm, pd, q, v, tau), f"aba {ctx}")
            close_vec(osid.aba(om, od, q, v, tau, fext), pin.aba(pm, pd, q, v, tau, fp), f"aba f_ext {ctx}")
        ke = osid.kinetic_energy(om, od, q, v)
        assert abs(ke - pin.computeKineticEnergy(pm, pd, q, v)) <= TOL * max(1.0, abs(ke)), ctx
        pe = osid.potential_energy(om, od, q)
        assert abs(pe - pin.computePotentialEnergy(pm, pd, q)) <= TOL * max(1.0, abs(pe)), ctx


def test_romeo_aba_with_armature(robot):
    """Romeo's 24 finger joints are massless, so M is singular and ABA undefined in both
    libraries; with the same armature (0.01 kg m^2) on every actuated dof both are well posed."""
    name, pm, om = robot
    if name != "romeo":
        pytest.skip("only Romeo has massless moving bodies")
    arm = np.zeros(om.nv)
    arm[6:] = 0.01
    om2 = om.with_armature(arm)
    pm2 = pm.copy()
    pm2.armature[:] = arm
    pd, od = pm2.createData(), om2.create_data()
    with pytest.raises(osid.OsidError, match="positive definite"):
        osid.aba(om, om.create_data(), osid.neutral(om), np.zeros(om.nv), np.zeros(om.nv))
    for k, q, v, a, tau, fext in samples(om2, 2):
        ctx = f"romeo+armature sample {k}"
        close_vec(osid.aba(om2, od, q, v, tau), pin.aba(pm2, pd, q, v, tau), f"aba {ctx}")
        close_vec(osid.rnea(om2, od, q, v, a), pin.rnea(pm2, pd, q, v, a), f"rnea {ctx}")
        close_mat(osid.crba(om2, od, q), full(pin.crba(pm2, pd, q)), f"crba {ctx}")


def test_kinematics_and_jacobians(robot):
    name, pm, om = robot
    pd, od = pm.createData(), om.create_data()
    refs = [("local", pin.LOCAL), ("world", pin.WORLD), ("local_world_aligned", pin.LOCAL_WORLD_ALIGNED)]
    rng = np.random.default_rng(7)
    frames = [f.name for f in pm.frames]
    for k, q, v, a, tau, fext in samples(om, 3):
        ctx = f"{name} sample {k}"
        pin.forwardKinematics(pm, pd, q, v, a)
        pin.updateFramePlacements(pm, pd)
        pin.computeJointJacobians(pm, pd, q)
        osid.forward_kinematics(om, od, q, v, a)
        for fname in rng.choice(frames, size=6, replace=False):
            fid = pm.getFrameId(fname)
            close_mat(osid.frame_placement(om, od, fname), pd.oMf[fid].homogeneous, f"placement {fname} {ctx}")
            for rs, rp in refs:
                close_mat(osid.frame_jacobian(om, od, fname, rs), pin.getFrameJacobian(pm, pd, fid, rp), f"J {fname} {rs} {ctx}")
                close_vec(osid.frame_velocity(om, od, fname, rs), pin.getFrameVelocity(pm, pd, fid, rp).vector, f"vel {fname} {rs} {ctx}")
                close_vec(osid.frame_classical_acceleration(om, od, fname, rs),
                          pin.getFrameClassicalAcceleration(pm, pd, fid, rp).vector, f"acc {fname} {rs} {ctx}")
        # Drift = classical acceleration at a = 0.
        pin.forwardKinematics(pm, pd, q, v, np.zeros(om.nv))
        fname = frames[-1]
        fid = pm.getFrameId(fname)
        for rs, rp in refs:
            close_vec(osid.frame_drift(om, od, q, v, fname, rs),
                      pin.getFrameClassicalAcceleration(pm, pd, fid, rp).vector, f"drift {fname} {rs} {ctx}")


def test_compute_all_terms(robot):
    """osid.compute_all_terms against pin.computeAllTerms (M, b, CoM, its velocity and Jacobian)
    and against pin.centerOfMass at q̈ = 0 for the CoM drift, to TOL relative."""
    name, pm, om = robot
    pd, od = pm.createData(), om.create_data()
    for k, q, v, a, tau, fext in samples(om, 7):
        ctx = f"{name} sample {k}"
        osid.compute_all_terms(om, od, q, v)
        pin.computeAllTerms(pm, pd, q, v)
        close_mat(od.M, full(pd.M), f"M {ctx}")
        close_vec(od.nle, pd.nle, f"nle {ctx}")
        close_vec(od.com, pd.com[0], f"com {ctx}")
        close_vec(od.vcom, pd.vcom[0], f"vcom {ctx}")
        close_mat(od.Jcom, pd.Jcom, f"Jcom {ctx}")
        pin.centerOfMass(pm, pd, q, v, np.zeros(om.nv))
        close_vec(od.acom, pd.acom[0], f"com drift {ctx}")
    with pytest.raises(Exception):
        osid.compute_all_terms(om, od, np.full(om.nq, np.nan), np.zeros(om.nv))
    with pytest.raises(Exception):
        osid.compute_all_terms(om, od, osid.neutral(om), np.zeros(3))


def test_com_and_centroidal(robot):
    name, pm, om = robot
    pd, od = pm.createData(), om.create_data()
    for k, q, v, a, tau, fext in samples(om, 4):
        ctx = f"{name} sample {k}"
        close_vec(osid.center_of_mass(om, od, q, v, a), pin.centerOfMass(pm, pd, q, v, a), f"com {ctx}")
        close_vec(od.vcom, pd.vcom[0], f"vcom {ctx}")
        close_vec(od.acom, pd.acom[0], f"acom {ctx}")
        pin.centerOfMass(pm, pd, q, v, np.zeros(om.nv))
        close_vec(osid.center_of_mass_drift(om, od, q, v), pd.acom[0], f"com drift {ctx}")
        close_mat(osid.jacobian_center_of_mass(om, od, q), pin.jacobianCenterOfMass(pm, pd, q), f"Jcom {ctx}")
        pin.ccrba(pm, pd, q, v)
        close_mat(osid.centroidal_map(om, od, q), pd.Ag, f"Ag {ctx}")
        pin.computeCentroidalMomentumTimeVariation(pm, pd, q, v, np.zeros(om.nv))
        h, dh = osid.centroidal_momentum(om, od, q, v)
        close_vec(h, pd.hg.vector, f"hg {ctx}")
        close_vec(dh, pd.dhg.vector, f"Ag drift {ctx}")


def test_configuration_ops(robot):
    name, pm, om = robot
    close_vec(osid.neutral(om), pin.neutral(pm), "neutral")
    for k, q, v, a, tau, fext in samples(om, 5):
        q1 = osid.random_configuration(om, seed=10**6 + k)
        qi = osid.integrate(om, q, v)
        qp = pin.integrate(pm, q, v)
        # q and -q are the same rotation: osid returns quat(q0) * exp(w/2); Pinocchio flips the
        # sign for some |w| > pi. Align the sign, then compare everything at full precision.
        if np.dot(qi[3:7], qp[3:7]) < 0:
            qi[3:7] *= -1
        close_vec(qi, qp, f"integrate {name} {k}")
        close_vec(osid.difference(om, q, q1), pin.difference(pm, q, q1), f"difference {name} {k}")


def test_mass_matrix_factorization(robot):
    """B with M^-1 = B B^T (lower triangular), and the B-products, against Pinocchio's M."""
    name, pm, om = robot
    if name == "romeo":
        arm = np.zeros(om.nv)
        arm[6:] = 0.01
        om = om.with_armature(arm)
        pm = pm.copy()
        pm.armature[:] = arm
    pd, od = pm.createData(), om.create_data()
    rng = np.random.default_rng(11)
    for k in range(20):
        q = osid.random_configuration(om, seed=500 + k)
        M = full(pin.crba(pm, pd, q))
        B = osid.mass_matrix_factor(om, od, q)
        assert np.allclose(B, np.tril(B), atol=0.0), "B must be lower triangular"
        close_mat(B @ B.T @ M, np.eye(om.nv), f"B B^T M {name} {k}")
        x = rng.normal(size=om.nv)
        close_vec(osid.apply_b(om, od, "B", x), B @ x, "B x")
        close_vec(osid.apply_b(om, od, "Bt", x), B.T @ x, "B^T x")
        close_vec(osid.apply_b(om, od, "Binv", x), np.linalg.solve(B, x), "B^-1 x")
        close_vec(osid.apply_b(om, od, "BinvT", x), np.linalg.solve(B.T, x), "B^-T x")
        close_vec(osid.apply_b(om, od, "Minv", x), np.linalg.solve(M, x), "M^-1 x")
