//! [`Data`]: the preallocated workspace of every algorithm. Built once from a [`Model`]; no
//! algorithm allocates afterwards.
use crate::model::Model;
use crate::spatial::{Force, Mat6, Motion, OriginInertia, SE3, Vec3};
use nalgebra::{DMatrix, DVector};

/// Workspace and results. Field names follow Pinocchio's `Data` (`oMi`, `liMi`, `v`, `a`, `f`, `M`,
/// `nle`, `com`, `Jcom`, `Ag`, …). Per-joint quantities are indexed by joint id, joint 0 being the
/// universe.
#[allow(non_snake_case)]
#[derive(Clone, Debug)]
pub struct Data {
    /// World placement of each joint frame.
    pub oMi: Vec<SE3>,
    /// Placement of each joint frame in its parent joint frame.
    pub liMi: Vec<SE3>,
    /// `(sin q, cos q)` of each revolute joint (others: unused), computed for all joints before
    /// the placements' recursion so that the calls overlap.
    pub joint_sin_cos: Vec<[f64; 2]>,
    /// World placement of each frame (after [`crate::update_frame_placements`]).
    pub oMf: Vec<SE3>,
    /// Spatial velocity of each joint frame, in that frame.
    pub v: Vec<Motion>,
    /// Spatial acceleration of each joint frame, in that frame (without gravity).
    pub a: Vec<Motion>,
    /// Spatial acceleration with the gravity offset (`a_gf[0] = −g`), used by RNEA.
    pub a_gf: Vec<Motion>,
    /// Body forces (RNEA) in the joint frames.
    pub f: Vec<Force>,
    /// Generalized forces (RNEA output).
    pub tau: DVector<f64>,
    /// Nonlinear effects `b(q, v)`.
    pub nle: DVector<f64>,
    /// Generalized gravity `g(q)`.
    pub g: DVector<f64>,
    /// Joint-space inertia matrix (full symmetric, after [`crate::crba`]).
    pub M: DMatrix<f64>,
    /// Forward-dynamics acceleration (after [`crate::aba`]).
    pub ddq: DVector<f64>,
    /// Composite inertias in the world frame, about the world origin (centroidal algorithms).
    pub oYcrb: Vec<OriginInertia>,
    /// Joint Jacobians in the world frame, columns `oMi · S_i` (6 × nv).
    pub J: DMatrix<f64>,
    /// Centre of mass of each subtree, world frame (`com[0]` is the whole robot's).
    pub com: Vec<Vec3>,
    /// Mass of each subtree.
    pub mass: Vec<f64>,
    /// CoM velocity and acceleration (world) of the whole robot.
    pub vcom: Vec3,
    pub acom: Vec3,
    /// CoM Jacobian (3 × nv).
    pub Jcom: DMatrix<f64>,
    /// Centroidal momentum matrix (6 × nv), linear rows first, about the CoM, world axes.
    pub Ag: DMatrix<f64>,
    /// Centroidal momentum `hg = Ag v` and its drift `Ȧg v`.
    pub hg: Force,
    pub dhg: Force,
    /// Kinetic and potential energy.
    pub kinetic_energy: f64,
    pub potential_energy: f64,
    // ABA workspace
    pub(crate) yaba: Vec<Mat6>,
    pub(crate) pa: Vec<Force>,
    pub(crate) c: Vec<Motion>,
    pub(crate) u_col: Vec<Mat6>,
    pub(crate) dinv: Vec<Mat6>,
    pub(crate) uu: Vec<[f64; 6]>,
    // LTDL factorization M = Lᵀ D L (L unit lower triangular, stored transposed: above the
    // diagonal of `ltdl`, so that each row of L is a contiguous column).
    pub(crate) ltdl: DMatrix<f64>,
    pub(crate) d: DVector<f64>,
    pub(crate) sqrt_d: DVector<f64>,
    pub(crate) ltdl_valid: bool,
}

impl Data {
    pub fn new(model: &Model) -> Data {
        let n = model.njoints;
        let nv = model.nv;
        Data {
            oMi: vec![SE3::identity(); n],
            liMi: vec![SE3::identity(); n],
            joint_sin_cos: vec![[0.0, 1.0]; n],
            oMf: vec![SE3::identity(); model.frames.len()],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            a_gf: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            tau: DVector::zeros(nv),
            nle: DVector::zeros(nv),
            g: DVector::zeros(nv),
            M: DMatrix::zeros(nv, nv),
            ddq: DVector::zeros(nv),
            oYcrb: vec![OriginInertia::zero(); n],
            J: DMatrix::zeros(6, nv),
            com: vec![Vec3::zeros(); n],
            mass: vec![0.0; n],
            vcom: Vec3::zeros(),
            acom: Vec3::zeros(),
            Jcom: DMatrix::zeros(3, nv),
            Ag: DMatrix::zeros(6, nv),
            hg: Force::zero(),
            dhg: Force::zero(),
            kinetic_energy: 0.0,
            potential_energy: 0.0,
            yaba: vec![Mat6::zeros(); n],
            pa: vec![Force::zero(); n],
            c: vec![Motion::zero(); n],
            u_col: vec![Mat6::zeros(); n],
            dinv: vec![Mat6::zeros(); n],
            uu: vec![[0.0; 6]; n],
            ltdl: DMatrix::zeros(nv, nv),
            d: DVector::zeros(nv),
            sqrt_d: DVector::zeros(nv),
            ltdl_valid: false,
        }
    }
}

impl Model {
    /// Allocates the workspace for this model.
    pub fn create_data(&self) -> Data {
        Data::new(self)
    }
}

impl Data {
    /// Checks that this workspace was created for `model` (same sizes).
    pub fn check(&self, model: &Model) -> crate::error::Result<()> {
        if self.oMi.len() != model.njoints || self.M.nrows() != model.nv || self.oMf.len() != model.frames.len() {
            return Err(crate::error::RbdError::InvalidArgument(
                "Data was created for another model (sizes differ); use model.create_data()".into(),
            ));
        }
        Ok(())
    }
}
