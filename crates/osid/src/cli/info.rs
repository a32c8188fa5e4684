//! `osid info`: model summary and a dynamics self-check with stated tolerances.
use nalgebra::{DMatrix, DVector};
use osid_rbd::{self as rbd, JointKind, Model, ReferenceFrame, UrdfOptions};
use rand::SeedableRng;
use rand::Rng;
use std::path::PathBuf;

/// `osid info`: the model and its dynamics self-check; exit 0 when every check passed.
#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    /// The robot's URDF file.
    #[arg(value_name = "MODEL.URDF")]
    model: PathBuf,
    /// A fixed base (default: a free-flyer root joint).
    #[arg(long)]
    fixed_base: bool,
    /// Accept moving bodies that are massless with their subtree (the mass matrix is then
    /// singular: the self-check fails).
    #[arg(long)]
    allow_massless: bool,
    /// A directory that contains ROS packages, for `package://` URIs (repeatable; default: the
    /// directory above the URDF's package, robots/<name>/x.urdf -> robots/).
    #[arg(long, value_name = "DIR")]
    package_dir: Vec<PathBuf>,
}

pub fn run(args: InfoArgs) -> Result<i32, String> {
    let path = args.model;
    let mut opts = UrdfOptions { free_flyer: !args.fixed_base, package_dirs: args.package_dir, ..Default::default() };
    opts.allow_massless_bodies = args.allow_massless;
    if opts.package_dirs.is_empty() {
        // Default package root: the directory above the URDF's package (robots/<name>/x.urdf → robots/).
        if let Some(p) = path.parent().and_then(|p| p.parent()) {
            opts.package_dirs.push(p.to_path_buf());
        }
    }
    let model = Model::from_urdf_file(&path, &opts).map_err(|e| e.to_string())?;
    print_model(&model);
    Ok(if self_check(&model) { 0 } else { 1 })
}

fn kind_name(k: &JointKind) -> &'static str {
    match k {
        JointKind::FreeFlyer => "free-flyer",
        JointKind::Revolute { .. } => "revolute",
        JointKind::RevoluteUnbounded { .. } => "continuous",
        JointKind::Prismatic { .. } => "prismatic",
    }
}

fn print_model(m: &Model) {
    println!("model '{}': nq = {}, nv = {}, {} joints (+ universe), {} frames, {} geometries", m.name, m.nq, m.nv, m.njoints - 1, m.frames.len(), m.geometries.len());
    println!("total mass: {:.3} kg   base: {}", m.total_mass(), if m.has_free_flyer { "free-flyer (q = [p, quat(x,y,z,w), joints])" } else { "fixed" });
    println!();
    println!("{:<4} {:<22} {:<11} {:<20} {:>9} {:>9} {:>8} {:>8} {:>9}  parent", "id", "joint", "type", "axis", "lower", "upper", "vel", "effort", "body kg");
    for j in 1..m.njoints {
        let k = &m.joints[j];
        let axis = k.axis().map(|a| format!("({:+.3},{:+.3},{:+.3})", a.x, a.y, a.z)).unwrap_or_else(|| "-".into());
        let iq = m.idx_q[j];
        let iv = m.idx_v[j];
        let (lo, hi) = match k {
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => (format!("{:.3}", m.lower_position_limit[iq]), format!("{:.3}", m.upper_position_limit[iq])),
            _ => ("-inf".into(), "inf".into()),
        };
        let (vel, eff) = if matches!(k, JointKind::FreeFlyer) { ("-".into(), "-".into()) } else { (format!("{:.2}", m.velocity_limit[iv]), format!("{:.1}", m.effort_limit[iv])) };
        println!("{:<4} {:<22} {:<11} {:<20} {:>9} {:>9} {:>8} {:>8} {:>9.3}  {}", j, m.names[j], kind_name(k), axis, lo, hi, vel, eff, m.inertias[j].mass, m.names[m.parents[j]]);
    }
    println!();
    let ops: Vec<&str> = m.frames.iter().filter(|f| matches!(f.kind, rbd::FrameKind::FixedJoint | rbd::FrameKind::Body)).map(|f| f.name.as_str()).collect();
    println!("frames ({}): {}", ops.len(), ops.join(", "));
    println!();
}

struct Check {
    ok: bool,
}
impl Check {
    fn line(&mut self, what: &str, value: f64, tol: f64) {
        let pass = value.is_finite() && value <= tol;
        self.ok &= pass;
        println!("  [{}] {:<52} {:>10.2e}  (tol {:.0e})", if pass { "PASS" } else { "FAIL" }, what, value, tol);
    }
}

fn rel(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).norm() / b.norm().max(1.0)
}

fn self_check(m: &Model) -> bool {
    println!("dynamics self-check (20 random states, seeded):");
    let mut c = Check { ok: true };
    let mut d = m.create_data();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (mut e_inv, mut e_sym, mut e_b, mut e_fd, mut e_energy, mut min_piv) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64, f64::INFINITY);
    let mut spd = true;
    let fd_frame = m.frames.len() - 1;
    for _ in 0..20 {
        let q = rbd::random_configuration(m, &mut rng);
        let v = DVector::from_fn(m.nv, |_, _| rng.random::<f64>() - 0.5);
        let tau = DVector::from_fn(m.nv, |_, _| rng.random::<f64>() - 0.5);
        let Ok(a) = rbd::aba(m, &mut d, &q, v.as_slice(), tau.as_slice(), None).map(DVector::from_column_slice) else {
            spd = false;
            continue;
        };
        let t2 = DVector::from_column_slice(rbd::rnea(m, &mut d, &q, v.as_slice(), a.as_slice(), None).unwrap());
        e_inv = e_inv.max(rel(&t2, &tau));
        let mm = rbd::crba(m, &mut d, &q).unwrap().clone();
        e_sym = e_sym.max((&mm - mm.transpose()).abs().max());
        if rbd::ltdl_factorize(m, &mut d).is_err() {
            spd = false;
            continue;
        }
        min_piv = min_piv.min(rbd::ltdl::ltdl_d(&d).iter().copied().fold(f64::INFINITY, f64::min));
        let b = rbd::b_dense(m, &d).unwrap();
        e_b = e_b.max((&b * b.transpose() * &mm - DMatrix::identity(m.nv, m.nv)).abs().max());
        // Finite-difference check of the LOCAL_WORLD_ALIGNED Jacobian of the last frame.
        rbd::forward_kinematics(m, &mut d, &q).unwrap();
        let j = rbd::frame_jacobian(m, &d, fd_frame, ReferenceFrame::LocalWorldAligned);
        let h = 1e-6;
        let mut qp = vec![0.0; m.nq];
        let mut qm = vec![0.0; m.nq];
        rbd::integrate(m, &q, (&v * h).as_slice(), &mut qp).unwrap();
        rbd::integrate(m, &q, (&v * -h).as_slice(), &mut qm).unwrap();
        rbd::forward_kinematics(m, &mut d, &qp).unwrap();
        let pp = rbd::frame_placement(m, &d, fd_frame).translation;
        rbd::forward_kinematics(m, &mut d, &qm).unwrap();
        let pm = rbd::frame_placement(m, &d, fd_frame).translation;
        let fd = (pp - pm) / (2.0 * h);
        let jv = (&j * &v).rows(0, 3).into_owned();
        e_fd = e_fd.max((jv - fd).norm() / fd.norm().max(1e-3));
        // Kinetic energy = ½ vᵀ M v.
        let ke = rbd::kinetic_energy(m, &mut d, &q, v.as_slice()).unwrap();
        let ke2 = 0.5 * v.dot(&(&mm * &v));
        e_energy = e_energy.max((ke - ke2).abs() / ke2.abs().max(1.0));
    }
    if !spd {
        println!("  [FAIL] mass matrix not positive definite (massless bodies? try an armature)");
        return false;
    }
    c.line("RNEA(q, v, ABA(q, v, tau)) = tau   (relative)", e_inv, 1e-9);
    c.line("M - M^T                             (max abs)", e_sym, 1e-12);
    c.line("B B^T M - I   (LTDL, M^-1 = B B^T)   (max abs)", e_b, 1e-9);
    c.line("J_lwa v vs finite difference        (relative)", e_fd, 1e-6);
    c.line("kinetic energy vs 1/2 v^T M v       (relative)", e_energy, 1e-12);
    println!("  [{}] {:<52} {:>10.2e}", if min_piv > 0.0 { "PASS" } else { "FAIL" }, "M positive definite: smallest LTDL pivot", min_piv);
    let q0 = rbd::neutral(m);
    let com = rbd::center_of_mass(m, &mut d, &q0, None, None).unwrap();
    println!("  CoM at the neutral configuration: ({:.4}, {:.4}, {:.4}) m", com.x, com.y, com.z);
    println!("{}", if c.ok { "self-check passed" } else { "self-check FAILED" });
    c.ok && min_piv > 0.0
}
