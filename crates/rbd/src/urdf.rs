//! URDF loader (urdf-rs), producing a [`Model`] in Pinocchio's conventions.
//!
//! * Joints: revolute, continuous (→ revolute-unbounded, `nq = 2`), prismatic and fixed. Fixed
//!   joints are merged into their parent body (inertias combined by the parallel-axis theorem) and
//!   kept as `FixedJoint` + `Body` frames.
//! * Optional free-flyer root joint `root_joint` (`q = [p, quat(x,y,z,w)]`, `v = [v, ω]` in the
//!   base frame); otherwise the root link is fixed to the world.
//! * Order: depth-first from the root link, siblings sorted by joint name — exactly what Pinocchio
//!   gets from urdfdom (whose joint table is a `std::map`), so `q` means the same in both.
//! * `package://pkg/path` is resolved against `package_dirs` (each a directory *containing*
//!   packages, as in Pinocchio), then against the directories of `ROS_PACKAGE_PATH`
//!   (colon-separated, each containing packages); `file://` and relative paths against the URDF's
//!   directory. No ROS tool is called.
//! * Elements osid does not read are skipped: urdf-rs drops unknown elements, and `<texture>`
//!   (which urdf-rs requires to have a `filename`, while iCub's and romeo_laas_small's are empty)
//!   is removed before parsing.
//! * Validation, each a typed [`RbdError`]: malformed XML, a missing parent/child link, a link
//!   with two parents or a cycle, unsupported joint types, a zero/non-finite axis, limits with
//!   `lower > upper` or negative effort/velocity, negative or non-finite masses, inertia tensors
//!   that are not positive semidefinite (unless [`UrdfOptions::allow_invalid_inertias`]), and a moving body with zero mass whose whole subtree is
//!   massless too (this makes `M` singular; a massless link carrying massive children is fine).
use crate::error::{RbdError, Result};
use crate::joint::JointKind;
use crate::model::{Frame, FrameKind, Geometry, GeometryRole, Model, Shape};
use crate::spatial::{Inertia, Mat3, Motion, SE3, Vec3, rpy_to_matrix};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// Options of the URDF loader.
#[derive(Clone, Debug, Default)]
pub struct UrdfOptions {
    /// Add a free-flyer root joint named `root_joint`.
    pub free_flyer: bool,
    /// Directories that contain ROS packages, for `package://` URIs.
    pub package_dirs: Vec<PathBuf>,
    /// Accept moving bodies that are massless together with their subtree (e.g. Romeo's fingers
    /// in example-robot-data). `M` is then singular unless an armature is added
    /// ([`Model::with_armature`]); ABA and the factorization report `NotPositiveDefinite`.
    pub allow_massless_bodies: bool,
    /// Accept link inertias that are physically invalid: a rotational inertia that is not positive
    /// semidefinite (e.g. TIAGo's `base_antenna_left_link` in example-robot-data). The tensor is
    /// kept as written, as Pinocchio does; without this option such a link is refused with
    /// [`RbdError::InvalidInertia`] naming it. A negative mass is refused either way.
    pub allow_invalid_inertias: bool,
}

impl Model {
    /// Loads a URDF file. See the module documentation of [`crate::urdf`].
    pub fn from_urdf_file(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<Model> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| RbdError::Io { path: path.display().to_string(), reason: e.to_string() })?;
        let dir = path.parent().map(|p| p.to_path_buf());
        build(&text, dir.as_deref(), options)
    }

    /// Loads a URDF document from a string; relative mesh paths resolve against the current dir.
    pub fn from_urdf_str(text: &str, options: &UrdfOptions) -> Result<Model> {
        build(text, None, options)
    }
}

fn pose_to_se3(p: &urdf_rs::Pose) -> SE3 {
    SE3 { rotation: rpy_to_matrix(p.rpy[0], p.rpy[1], p.rpy[2]), translation: Vec3::new(p.xyz[0], p.xyz[1], p.xyz[2]) }
}

fn finite3(x: &[f64; 3]) -> bool {
    x.iter().all(|v| v.is_finite())
}

fn parse_robot(text: &str) -> Result<urdf_rs::Robot> {
    // urdf-rs is not documented as panic-free on arbitrary input; never let a panic escape.
    // The panic hook is process-global: serialise the take/set/restore so that concurrent loads
    // cannot leave the silent hook installed for good (thread A takes the real hook, B takes A's
    // silent one, A restores the real one, B then "restores" the silent one).
    static HOOK_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _guard = HOOK_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let t = text.to_string();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let r = std::panic::catch_unwind(move || urdf_rs::read_from_string(&without_textures(&t)));
    std::panic::set_hook(hook);
    match r {
        Ok(Ok(robot)) => Ok(robot),
        Ok(Err(e)) => Err(RbdError::MalformedUrdf(e.to_string())),
        Err(_) => Err(RbdError::MalformedUrdf("the XML parser failed on this input".into())),
    }
}

/// The document with every `<texture>` element removed (osid reads no texture; urdf-rs refuses a
/// `<texture/>` without `filename`). Text that is not XML is passed on for urdf-rs to report.
fn without_textures(text: &str) -> String {
    fn strip(e: &mut xml::Element) {
        e.children.retain(|c| !matches!(c, xml::Xml::ElementNode(c) if c.name == "texture"));
        for c in &mut e.children {
            if let xml::Xml::ElementNode(c) = c {
                strip(c);
            }
        }
    }
    let Ok(mut root) = text.parse::<xml::Element>() else { return text.to_string() };
    strip(&mut root);
    format!("{root}")
}

fn link_inertia(link: &urdf_rs::Link) -> Result<Inertia> {
    let i = &link.inertial;
    let m = i.mass.value;
    if !m.is_finite() {
        return Err(RbdError::NonFinite { link: link.name.clone(), field: "mass" });
    }
    if !finite3(&i.origin.xyz.0) || !finite3(&i.origin.rpy.0) {
        return Err(RbdError::NonFinite { link: link.name.clone(), field: "inertial origin" });
    }
    let t = &i.inertia;
    let vals = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    if vals.iter().any(|v| !v.is_finite()) {
        return Err(RbdError::NonFinite { link: link.name.clone(), field: "inertia" });
    }
    let ic = Mat3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
    let o = pose_to_se3(&i.origin);
    Ok(Inertia { mass: m, lever: o.translation, rotational: o.rotation * ic * o.rotation.transpose() })
}

fn check_inertia(y: &Inertia, joint: &str, link: &str, allow_invalid: bool) -> Result<()> {
    if y.mass < 0.0 {
        return Err(RbdError::InvalidInertia {
            joint: joint.into(),
            link: link.into(),
            reason: format!("negative mass {}", y.mass),
        });
    }
    if allow_invalid {
        return Ok(());
    }
    let sym = (y.rotational + y.rotational.transpose()) * 0.5;
    let eig = sym.symmetric_eigenvalues();
    let scale = eig.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-12);
    if eig.iter().any(|&e| e < -1e-9 * scale.max(1.0)) {
        return Err(RbdError::InvalidInertia {
            joint: joint.into(),
            link: link.into(),
            reason: format!(
                "rotational inertia is not positive semidefinite (eigenvalues {:?}; UrdfOptions::allow_invalid_inertias accepts it)",
                eig.as_slice()
            ),
        });
    }
    Ok(())
}

/// The directories of `ROS_PACKAGE_PATH` (colon-separated; empty entries skipped).
fn ros_package_path() -> Vec<PathBuf> {
    std::env::var_os("ROS_PACKAGE_PATH")
        .map(|v| std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()).collect())
        .unwrap_or_default()
}

/// `package://pkg/rel` in the first root that contains `pkg` (or that *is* `pkg`).
fn resolve_package(pkg: &str, rel: &str, roots: &[PathBuf]) -> Option<PathBuf> {
    roots.iter().find_map(|root| {
        let inside = root.join(pkg).join(rel);
        let is_pkg = root.file_name().is_some_and(|n| n == pkg);
        [Some(inside), is_pkg.then(|| root.join(rel))].into_iter().flatten().find(|c| c.exists())
    })
}

/// The file a mesh URI names: `package://` through `roots` (the package directories, then
/// `ROS_PACKAGE_PATH`), `file://` and plain paths relative to the URDF's directory.
fn resolve_mesh(uri: &str, urdf_dir: Option<&Path>, roots: &[PathBuf]) -> Option<PathBuf> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let (pkg, rel) = rest.split_once('/').unwrap_or((rest, ""));
        return resolve_package(pkg, rel, roots);
    }
    let p = if let Some(rest) = uri.strip_prefix("file://") { PathBuf::from(rest) } else { PathBuf::from(uri) };
    let p = if p.is_relative() { urdf_dir.map(|d| d.join(&p)).unwrap_or(p) } else { p };
    if p.exists() { Some(p) } else { None }
}

fn shape_of(g: &urdf_rs::Geometry, urdf_dir: Option<&Path>, dirs: &[PathBuf], link: &str) -> Result<Shape> {
    let bad = || RbdError::NonFinite { link: link.to_string(), field: "geometry" };
    Ok(match g {
        urdf_rs::Geometry::Box { size } => {
            if !finite3(&size.0) {
                return Err(bad());
            }
            Shape::Box { size: Vec3::new(size[0], size[1], size[2]) }
        }
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
        urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder { radius: *radius, length: *length },
        urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule { radius: *radius, length: *length },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let s = scale.as_ref().map(|s| Vec3::new(s[0], s[1], s[2])).unwrap_or(Vec3::new(1.0, 1.0, 1.0));
            Shape::Mesh { uri: filename.clone(), path: resolve_mesh(filename, urdf_dir, dirs), scale: s }
        }
    })
}

struct Builder<'a> {
    robot: &'a urdf_rs::Robot,
    links: HashMap<&'a str, usize>,
    children: HashMap<&'a str, Vec<usize>>, // link name -> joint indices (sorted by joint name)
    urdf_dir: Option<&'a Path>,
    opts: &'a UrdfOptions,
    /// Where `package://` URIs are looked for: `opts.package_dirs`, then `ROS_PACKAGE_PATH`.
    package_roots: Vec<PathBuf>,
    materials: HashMap<&'a str, [f64; 4]>,
    m: Model,
}

impl<'a> Builder<'a> {
    fn add_joint(&mut self, name: &str, parent: usize, placement: SE3, kind: JointKind, limits: (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>)) -> usize {
        let m = &mut self.m;
        let id = m.njoints;
        m.njoints += 1;
        m.names.push(name.to_string());
        m.parents.push(parent);
        m.joint_placements.push(placement);
        m.joints.push(kind);
        m.idx_q.push(m.nq);
        m.idx_v.push(m.nv);
        m.nqs.push(kind.nq());
        m.nvs.push(kind.nv());
        m.nq += kind.nq();
        m.nv += kind.nv();
        m.inertias.push(Inertia::zero());
        m.lower_position_limit.extend(limits.0);
        m.upper_position_limit.extend(limits.1);
        m.velocity_limit.extend(limits.2);
        m.effort_limit.extend(limits.3);
        id
    }

    fn add_frame(&mut self, name: &str, parent_joint: usize, placement: SE3, kind: FrameKind) {
        self.m.frames.push(Frame { name: name.to_string(), parent_joint, placement, kind });
    }

    /// Attaches link `li` (its inertia, geometry, body frame) to joint `joint` at `placement`
    /// (= jointMlink), then recurses into its child joints.
    fn visit_link(&mut self, li: usize, joint: usize, placement: SE3, depth: usize) -> Result<()> {
        if depth > 10_000 {
            return Err(RbdError::NotATree("kinematic chain deeper than 10000 links".into()));
        }
        let link = &self.robot.links[li];
        let y = link_inertia(link)?;
        check_inertia(&y, &self.m.names[joint], &link.name, self.opts.allow_invalid_inertias)?;
        let yj = placement.act_inertia(&y);
        self.m.inertias[joint] = self.m.inertias[joint] + yj;
        self.add_frame(&link.name, joint, placement, FrameKind::Body);
        for (k, c) in link.collision.iter().enumerate() {
            let shape = shape_of(&c.geometry, self.urdf_dir, &self.package_roots, &link.name)?;
            self.m.geometries.push(Geometry {
                name: c.name.clone().unwrap_or_else(|| format!("{}_collision_{k}", link.name)),
                link: link.name.clone(),
                parent_joint: joint,
                placement: placement * pose_to_se3(&c.origin),
                shape,
                role: GeometryRole::Collision,
                rgba: None,
            });
        }
        for (k, v) in link.visual.iter().enumerate() {
            let shape = shape_of(&v.geometry, self.urdf_dir, &self.package_roots, &link.name)?;
            let rgba = v.material.as_ref().and_then(|mat| {
                mat.color.as_ref().map(|c| c.rgba.0).or_else(|| self.materials.get(mat.name.as_str()).copied())
            });
            self.m.geometries.push(Geometry {
                name: v.name.clone().unwrap_or_else(|| format!("{}_visual_{k}", link.name)),
                link: link.name.clone(),
                parent_joint: joint,
                placement: placement * pose_to_se3(&v.origin),
                shape,
                role: GeometryRole::Visual,
                rgba,
            });
        }
        let kids = self.children.get(link.name.as_str()).cloned().unwrap_or_default();
        for ji in kids {
            let j = &self.robot.joints[ji];
            if !finite3(&j.origin.xyz.0) || !finite3(&j.origin.rpy.0) {
                return Err(RbdError::NonFinite { link: j.child.link.clone(), field: "joint origin" });
            }
            let origin = placement * pose_to_se3(&j.origin);
            let child = self.links[j.child.link.as_str()];
            let axis_raw = j.axis.xyz.0;
            let axis = || -> Result<Vec3> {
                if !finite3(&axis_raw) {
                    return Err(RbdError::InvalidAxis { joint: j.name.clone(), axis: axis_raw, reason: "non-finite" });
                }
                let a = Vec3::new(axis_raw[0], axis_raw[1], axis_raw[2]);
                let n = a.norm();
                if n < 1e-9 {
                    return Err(RbdError::InvalidAxis { joint: j.name.clone(), axis: axis_raw, reason: "zero vector" });
                }
                Ok(a / n)
            };
            let lim = &j.limit;
            let check_lim = |bounded: bool| -> Result<()> {
                let vals = [lim.effort, lim.velocity];
                if vals.iter().any(|v| v.is_nan()) || (bounded && (lim.lower.is_nan() || lim.upper.is_nan())) {
                    return Err(RbdError::InvalidLimits { joint: j.name.clone(), reason: "NaN in <limit>".into() });
                }
                if bounded && lim.lower > lim.upper {
                    return Err(RbdError::InvalidLimits {
                        joint: j.name.clone(),
                        reason: format!("lower {} > upper {}", lim.lower, lim.upper),
                    });
                }
                if lim.effort < 0.0 || lim.velocity < 0.0 {
                    return Err(RbdError::InvalidLimits {
                        joint: j.name.clone(),
                        reason: format!("negative effort {} or velocity {}", lim.effort, lim.velocity),
                    });
                }
                Ok(())
            };
            match j.joint_type {
                urdf_rs::JointType::Fixed => {
                    self.add_frame(&j.name, joint, origin, FrameKind::FixedJoint);
                    self.visit_link(child, joint, origin, depth + 1)?;
                }
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Prismatic => {
                    check_lim(true)?;
                    let a = axis()?;
                    let kind = if j.joint_type == urdf_rs::JointType::Revolute {
                        JointKind::Revolute { axis: a }
                    } else {
                        JointKind::Prismatic { axis: a }
                    };
                    let id = self.add_joint(
                        &j.name,
                        joint,
                        origin,
                        kind,
                        (vec![lim.lower], vec![lim.upper], vec![lim.velocity], vec![lim.effort]),
                    );
                    self.add_frame(&j.name, id, SE3::identity(), FrameKind::Joint);
                    self.visit_link(child, id, SE3::identity(), depth + 1)?;
                }
                urdf_rs::JointType::Continuous => {
                    check_lim(false)?;
                    let a = axis()?;
                    let id = self.add_joint(
                        &j.name,
                        joint,
                        origin,
                        JointKind::RevoluteUnbounded { axis: a },
                        (vec![-1.01, -1.01], vec![1.01, 1.01], vec![lim.velocity], vec![lim.effort]),
                    );
                    self.add_frame(&j.name, id, SE3::identity(), FrameKind::Joint);
                    self.visit_link(child, id, SE3::identity(), depth + 1)?;
                }
                ref other => {
                    return Err(RbdError::UnsupportedJoint { joint: j.name.clone(), kind: format!("{other:?}").to_lowercase() });
                }
            }
        }
        Ok(())
    }
}

/// Every link must be reachable from the root (otherwise a cycle hides somewhere).
fn check_connected(robot: &urdf_rs::Robot, by_parent: &BTreeMap<&str, Vec<usize>>, root: &str) -> Result<()> {
    let mut reached: std::collections::HashSet<&str> = std::collections::HashSet::new();
    reached.insert(root);
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        if let Some(js) = by_parent.get(l) {
            for &ji in js {
                let c = robot.joints[ji].child.link.as_str();
                // Links have at most one parent (checked above): no link is reached twice.
                if reached.insert(c) {
                    stack.push(c);
                }
            }
        }
    }
    if reached.len() != robot.links.len() {
        let mut lost: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).filter(|n| !reached.contains(n)).collect();
        lost.sort_unstable();
        lost.truncate(8);
        return Err(RbdError::NotATree(format!(
            "links {lost:?} are not connected to the root link '{root}' (their joints form a cycle)"
        )));
    }
    Ok(())
}

/// The model with the universe joint only, before the tree is visited.
fn empty_model(name: &str, opts: &UrdfOptions) -> Model {
    Model {
        name: name.to_string(),
        njoints: 1,
        nq: 0,
        nv: 0,
        names: vec!["universe".into()],
        parents: vec![0],
        joint_placements: vec![SE3::identity()],
        joints: vec![JointKind::FreeFlyer], // placeholder for the universe, never used
        idx_q: vec![0],
        idx_v: vec![0],
        nqs: vec![0],
        nvs: vec![0],
        inertias: vec![Inertia::zero()],
        lower_position_limit: vec![],
        upper_position_limit: vec![],
        velocity_limit: vec![],
        effort_limit: vec![],
        armature: vec![],
        frames: vec![Frame { name: "universe".into(), parent_joint: 0, placement: SE3::identity(), kind: FrameKind::FixedJoint }],
        geometries: vec![],
        gravity: Motion { linear: Vec3::new(0.0, 0.0, -9.81), angular: Vec3::zeros() },
        has_free_flyer: opts.free_flyer,
        supports: vec![],
        subtrees: vec![],
        dof_parent: vec![],
        dof_ancestors: vec![],
        dof_ancestors_start: vec![],
        dof_joint: vec![],
        package_dirs: opts.package_dirs.clone(),
    }
}

fn build(text: &str, urdf_dir: Option<&Path>, opts: &UrdfOptions) -> Result<Model> {
    let robot = parse_robot(text)?;
    if robot.links.is_empty() {
        return Err(RbdError::MalformedUrdf("the robot has no link".into()));
    }
    let mut links = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if links.insert(l.name.as_str(), i).is_some() {
            return Err(RbdError::MalformedUrdf(format!("duplicate link name '{}'", l.name)));
        }
    }
    let mut joint_names = std::collections::HashSet::new();
    let mut parent_of: HashMap<&str, &str> = HashMap::new();
    let mut by_parent: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        if !joint_names.insert(j.name.as_str()) {
            return Err(RbdError::MalformedUrdf(format!("duplicate joint name '{}'", j.name)));
        }
        if !links.contains_key(j.parent.link.as_str()) {
            return Err(RbdError::MissingLink { joint: j.name.clone(), role: "parent", link: j.parent.link.clone() });
        }
        if !links.contains_key(j.child.link.as_str()) {
            return Err(RbdError::MissingLink { joint: j.name.clone(), role: "child", link: j.child.link.clone() });
        }
        if j.parent.link == j.child.link {
            return Err(RbdError::NotATree(format!("joint '{}' connects link '{}' to itself", j.name, j.child.link)));
        }
        if let Some(prev) = parent_of.insert(j.child.link.as_str(), j.parent.link.as_str()) {
            return Err(RbdError::NotATree(format!(
                "link '{}' has two parents ('{}' and '{}')",
                j.child.link, prev, j.parent.link
            )));
        }
        by_parent.entry(j.parent.link.as_str()).or_default().push(i);
    }
    let roots: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).filter(|n| !parent_of.contains_key(n)).collect();
    if roots.is_empty() {
        let mut names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        names.sort_unstable();
        names.truncate(8);
        return Err(RbdError::NotATree(format!("no root link: the joints form a cycle through links {names:?}")));
    }
    if roots.len() > 1 {
        return Err(RbdError::NotATree(format!("several root links: {roots:?}")));
    }
    check_connected(&robot, &by_parent, roots[0])?;
    let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
    for (p, mut js) in by_parent {
        js.sort_by(|&a, &b| robot.joints[a].name.cmp(&robot.joints[b].name));
        children.insert(p, js);
    }
    let materials = robot
        .materials
        .iter()
        .filter_map(|m| m.color.as_ref().map(|c| (m.name.as_str(), c.rgba.0)))
        .collect();
    let model = empty_model(&robot.name, opts);
    let package_roots = opts.package_dirs.iter().cloned().chain(ros_package_path()).collect();
    let mut b = Builder { robot: &robot, links: links.clone(), children, urdf_dir, opts, package_roots, materials, m: model };
    let root = links[roots[0]];
    if opts.free_flyer {
        let inf = f64::INFINITY;
        let id = b.add_joint(
            "root_joint",
            0,
            SE3::identity(),
            JointKind::FreeFlyer,
            (vec![-inf; 7], vec![inf; 7], vec![inf; 6], vec![inf; 6]),
        );
        b.add_frame("root_joint", id, SE3::identity(), FrameKind::Joint);
        b.visit_link(root, id, SE3::identity(), 0)?;
    } else {
        b.visit_link(root, 0, SE3::identity(), 0)?;
    }
    let mut m = b.m;
    m.finalize();
    // A moving body that is massless together with its whole subtree makes M singular.
    for j in 1..m.njoints {
        let sub_mass: f64 = m.subtrees[j].iter().map(|&k| m.inertias[k].mass).sum();
        if sub_mass <= 0.0 && !opts.allow_massless_bodies {
            let link = m.frames.iter().find(|f| f.parent_joint == j && f.kind == FrameKind::Body).map(|f| f.name.clone()).unwrap_or_default();
            return Err(RbdError::InvalidInertia {
                joint: m.names[j].clone(),
                link,
                reason: "zero mass on a moving body and its whole subtree (M would be singular)".into(),
            });
        }
    }
    if m.nv == 0 {
        return Err(RbdError::MalformedUrdf("the model has no degree of freedom".into()));
    }
    Ok(m)
}
