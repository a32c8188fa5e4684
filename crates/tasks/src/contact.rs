//! Contacts (thesis §3.1.1, (3.3)–(3.8); the spatial reduction (3.46)–(3.49)): points, planar patches (N points on one body), sliding
//! contacts, friction models, and force-continuous transitions.
//!
//! Forces are the **environment's reaction on the robot**, one 3-D force per contact point in world
//! axes, entering the dynamics as `M q̈ + b = Sᵀτ + Σ_k J_kᵀ f_k` (`J_k`: the point's
//! LOCAL_WORLD_ALIGNED linear Jacobian), with the unilateral condition (3.4) `n · f_k ≥ 0`.
//!
//! Motion constraint (3.3) rows `C q̈ = −d`:
//! * point contact: `C = J_k` (3 rows), `d` = the point's classical acceleration at `q̈ = 0`;
//! * planar contact with ≥ 3 non-collinear points (a 6-D contact): `C = J_o` (6 rows, the contact
//!   frame's LOCAL_WORLD_ALIGNED Jacobian) and `d = J̇_o q̇` — `ker(J_c) = ker(J_o)` (3.49), and 6
//!   independent rows instead of `3 N` redundant ones;
//! * planar contact with collinear points (an edge): five rows, the first point's acceleration
//!   and the angular acceleration about the two axes across the edge (the rotation about the
//!   edge stays free, §4.4.1);
//! * one point: `C = X J_o` (3.48), its three rows, with the exact point drift (including the
//!   `ω × (ω × p)` term the thesis drops);
//! * sliding contact (thesis §4.2): only the normal translation and the two tilts,
//!   `C = [nᵀ J_v; t₁ᵀ J_ω; t₂ᵀ J_ω]`, and frictionless tangential forces (`t·f = 0`).
//!
//! Contact-motion feedback (optional, [`MotionFeedback`], off by default): the motion rows ask
//! `C q̈ + d = −K_p e − K_d C q̇` instead of `C q̈ + d = 0`, `e` the drift of the contact frame
//! (points) from where it was when the contact was added, as TSID's contact tasks do (a PD on
//! the contact's position and velocity inside its acceleration constraint). A rigid plant keeps
//! `e = 0` and the rows are the plain ones; a soft or creeping one (MuJoCo's contacts, rapier's
//! multibody feet) is pulled back.
//!
//! Friction: `Unbounded` tangential forces (the thesis's high-friction model), or a linearized cone
//! with `g` generators `v_j = μ (cos 2πj/g t₁ + sin 2πj/g t₂) + n` (3.7), written as its `g` facet
//! inequalities `(v_j × v_{j+1}) · f ≥ 0` (the same polyhedral cone as `f = V λ, λ ≥ 0` (3.8)
//! without adding `λ` variables). The generators lie on the cone: an inner approximation.
use crate::error::TaskError;
use nalgebra::Vector3;

/// Friction model of a contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Friction {
    /// Tangential forces unconstrained (the thesis's high-friction point-contact model).
    Unbounded,
    /// Linearized Coulomb cone with `generators` edges (≥ 3).
    Pyramid { mu: f64, generators: usize },
}

/// Geometry of a contact on one body frame.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactGeometry {
    /// The frame origin.
    Point,
    /// Points given in the frame's coordinates (e.g. the four sole corners).
    Planar { points: Vec<Vector3<f64>> },
}

/// The PD of the contact-motion feedback: desired contact acceleration `−kp e − kd ė` (1/s², 1/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionFeedback {
    pub kp: f64,
    pub kd: f64,
}

/// A contact description (what the user adds to a controller).
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    pub name: String,
    pub frame: String,
    pub geometry: ContactGeometry,
    /// Direction of the reaction force on the robot, in the frame's coordinates (unit).
    pub normal: Vector3<f64>,
    pub friction: Friction,
    /// Bounds on each point's normal force (N); `max_normal` may be `f64::INFINITY`.
    pub min_normal: f64,
    pub max_normal: f64,
    /// Only the normal translation and the two tilts are constrained.
    pub sliding: bool,
    /// Contact-motion feedback on the constrained directions (`None`: the plain rows).
    pub motion_feedback: Option<MotionFeedback>,
}

impl Contact {
    /// A point contact at the origin of `frame`, normal `+z` of the frame.
    pub fn point(name: &str, frame: &str) -> Contact {
        Contact {
            name: name.into(),
            frame: frame.into(),
            geometry: ContactGeometry::Point,
            normal: Vector3::z(),
            friction: Friction::Unbounded,
            min_normal: 0.0,
            max_normal: f64::INFINITY,
            sliding: false,
            motion_feedback: None,
        }
    }
    /// A planar contact through `points` (frame coordinates), normal `+z` of the frame.
    pub fn planar(name: &str, frame: &str, points: Vec<Vector3<f64>>) -> Contact {
        Contact { geometry: ContactGeometry::Planar { points }, ..Contact::point(name, frame) }
    }
    /// A rectangular patch `lx × ly` centred on the frame origin in its x-y plane.
    pub fn rectangle(name: &str, frame: &str, lx: f64, ly: f64) -> Contact {
        let (a, b) = (lx / 2.0, ly / 2.0);
        let pts = vec![Vector3::new(a, b, 0.0), Vector3::new(-a, b, 0.0), Vector3::new(-a, -b, 0.0), Vector3::new(a, -b, 0.0)];
        Contact::planar(name, frame, pts)
    }
    pub fn with_motion_feedback(mut self, feedback: Option<MotionFeedback>) -> Self {
        self.motion_feedback = feedback;
        self
    }
    pub fn with_friction(mut self, f: Friction) -> Self {
        self.friction = f;
        self
    }
    pub fn with_normal(mut self, n: Vector3<f64>) -> Self {
        self.normal = n;
        self
    }
    pub fn with_sliding(mut self, s: bool) -> Self {
        self.sliding = s;
        self
    }
    pub fn with_normal_bounds(mut self, min: f64, max: f64) -> Self {
        self.min_normal = min;
        self.max_normal = max;
        self
    }

    /// Contact points in frame coordinates.
    pub fn points(&self) -> Vec<Vector3<f64>> {
        match &self.geometry {
            ContactGeometry::Point => vec![Vector3::zeros()],
            ContactGeometry::Planar { points } => points.clone(),
        }
    }

    pub fn num_points(&self) -> usize {
        match &self.geometry {
            ContactGeometry::Point => 1,
            ContactGeometry::Planar { points } => points.len(),
        }
    }

    /// Rank of the point set's spatial-force map X (3.48): 3 (one point), 5 (collinear), 6.
    pub fn rank(&self) -> usize {
        let p = match &self.geometry {
            ContactGeometry::Point => return 3,
            ContactGeometry::Planar { points } => points.as_slice(),
        };
        if p.len() <= 1 {
            return 3;
        }
        let scale = p.iter().map(|x| (x - p[0]).norm()).fold(0.0, f64::max).max(1e-12);
        let d = (p[1..].iter().map(|x| x - p[0]).max_by(|a, b| a.norm().partial_cmp(&b.norm()).unwrap())).unwrap();
        let noncollinear = p.iter().any(|x| (x - p[0]).cross(&d).norm() > 1e-6 * scale * scale);
        if noncollinear { 6 } else { 5 }
    }

    /// Whether the motion rows are the frame's six (a planar contact of full rank, not
    /// sliding); otherwise they are the points' accelerations (a point, or collinear points:
    /// an edge contact leaves the rotation about the edge free, §4.4.1).
    pub fn frame_rows(&self) -> bool {
        !self.sliding && matches!(self.geometry, ContactGeometry::Planar { .. }) && self.rank() == 6
    }

    /// Number of motion-constraint rows.
    pub fn motion_rows(&self) -> usize {
        if self.sliding {
            3
        } else if self.frame_rows() {
            6
        } else if self.is_edge() {
            5
        } else {
            3 * self.num_points()
        }
    }

    /// Collinear points (an edge, rank 5): the motion rows are the first point's acceleration
    /// and the angular acceleration across the edge — five independent rows, whatever the
    /// velocity (the two points' six rows have rank 5 and inconsistent drifts: their
    /// along-edge accelerations differ by `|ω × u|²`).
    pub fn is_edge(&self) -> bool {
        !self.sliding && matches!(self.geometry, ContactGeometry::Planar { .. }) && self.num_points() >= 2 && self.rank() == 5
    }

    /// Number of force-constraint rows (normal bounds + friction facets or sliding equalities).
    pub fn force_rows(&self) -> usize {
        let per_point = 1 + if self.sliding {
            2
        } else {
            match self.friction {
                Friction::Unbounded => 0,
                Friction::Pyramid { generators, .. } => generators,
            }
        };
        per_point * self.num_points()
    }

    /// Validates the description.
    pub fn validate(&self) -> Result<(), TaskError> {
        let bad = |r: &str| Err(TaskError::InvalidContact { contact: self.name.clone(), reason: r.into() });
        let n = self.normal.norm();
        if !(n.is_finite() && n > 1e-9) {
            return bad("the normal must be a non-zero finite vector");
        }
        if self.points().iter().any(|p| !p.iter().all(|x| x.is_finite())) {
            return bad("non-finite contact point");
        }
        if self.num_points() == 0 {
            return bad("a planar contact needs at least one point");
        }
        if let Friction::Pyramid { mu, generators } = self.friction {
            if !(mu > 0.0 && mu.is_finite()) || generators < 3 {
                return bad("friction pyramid needs mu > 0 and at least 3 generators");
            }
        }
        if let Some(MotionFeedback { kp, kd }) = self.motion_feedback
            && !(kp.is_finite() && kd.is_finite() && kp >= 0.0 && kd >= 0.0)
        {
            return bad("motion feedback gains must be finite and >= 0");
        }
        if self.min_normal.is_nan() || self.max_normal.is_nan() || self.min_normal < 0.0 || self.min_normal > self.max_normal {
            return bad("normal force bounds must satisfy 0 <= min <= max");
        }
        Ok(())
    }
}

/// Force-continuous transitions: the bound on every point's normal force ramps linearly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ramp {
    /// Fully active.
    None,
    /// Being added: the upper bound grows from 0 to `peak` over `[t0, t0 + duration]`, then is
    /// released to the contact's own `max_normal`.
    Up { t0: f64, duration: f64, peak: f64 },
    /// Being removed: the upper bound decreases from `start` to 0 over `[t0, t0 + duration]`,
    /// then the contact is dropped.
    Down { t0: f64, duration: f64, start: f64 },
}

impl Ramp {
    /// The current cap on each point's normal force at time `t` (`None`: no cap).
    pub fn cap(&self, t: f64) -> Option<f64> {
        match *self {
            Ramp::None => None,
            Ramp::Up { t0, duration, peak } => {
                let s = ((t - t0) / duration).clamp(0.0, 1.0);
                if s >= 1.0 { None } else { Some(peak * s) }
            }
            Ramp::Down { t0, duration, start } => {
                let s = ((t - t0) / duration).clamp(0.0, 1.0);
                Some(start * (1.0 - s))
            }
        }
    }
    /// Whether a removal ramp has finished at `t`.
    pub fn finished_removal(&self, t: f64) -> bool {
        matches!(*self, Ramp::Down { t0, duration, .. } if t >= t0 + duration)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edge_has_five_motion_rows() {
        let v = |x, y| Vector3::new(x, y, 0.0);
        let edge = Contact::planar("e", "f", vec![v(0.1, 0.05), v(0.1, -0.05)]);
        assert!(edge.is_edge() && !edge.frame_rows());
        assert_eq!(edge.motion_rows(), 5);
        let three_on_a_line = Contact::planar("e", "f", vec![v(0.1, 0.05), v(0.1, 0.0), v(0.1, -0.05)]);
        assert_eq!(three_on_a_line.motion_rows(), 5);
        let sole = Contact::planar("s", "f", vec![v(0.1, 0.05), v(0.1, -0.05), v(-0.1, 0.0)]);
        assert!(sole.frame_rows() && !sole.is_edge());
        assert_eq!(sole.motion_rows(), 6);
        assert_eq!(Contact::point("p", "f").motion_rows(), 3);
    }
}
