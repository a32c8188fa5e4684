//! `min_leg_distance`: the native simulator skips robot–robot pairs, so this monitor measures
//! the distance between the two legs' collision shapes every tick (parry) — the legs being the
//! bodies on the kinematic path from each walking foot (or each frame of `legs`) up to, not
//! including, the base body.
use super::{Monitor, RunEnd, TickView};
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary};
use crate::spec::Scenario;
use osid_rbd::{GeometryRole, Model, SE3};
use osid_sim::collision::{robot_shape, se3_to_pose};
use parry3d_f64::shape::SharedShape;

/// A collision shape on a leg: its joint, its placement in the joint frame, the shape.
struct LegShape {
    joint: usize,
    placement: SE3,
    shape: SharedShape,
}

pub struct LegDistance {
    legs: [Vec<LegShape>; 2],
    limit: f64,
    min: f64,
    at: f64,
}

/// The joints from `joint` up to the base body (excluded): the base's joint is the first one
/// whose parent is the universe.
fn chain(model: &Model, mut joint: usize) -> Vec<usize> {
    let mut out = vec![];
    while joint != 0 && model.parents[joint] != 0 {
        out.push(joint);
        joint = model.parents[joint];
    }
    out
}

impl LegDistance {
    pub fn new(sc: &Scenario, model: &Model) -> Result<Option<LegDistance>, ScenarioError> {
        let Some(limit) = &sc.spec.checks.min_leg_distance else { return Ok(None) };
        let feet = leg_ends(sc, model, limit)?;
        let mut legs: [Vec<LegShape>; 2] = [vec![], vec![]];
        for (k, (name, f)) in feet.into_iter().enumerate() {
            let joints = chain(model, model.frames[f].parent_joint);
            for g in model.geometries.iter().filter(|g| g.role == GeometryRole::Collision && joints.contains(&g.parent_joint)) {
                let (shape, extra) = robot_shape(model, g)?;
                legs[k].push(LegShape { joint: g.parent_joint, placement: g.placement * extra, shape });
            }
            if legs[k].is_empty() {
                return Err(sc.err_at(limit, format!("min_leg_distance: the leg of `{name}` has no collision shape")));
            }
        }
        Ok(Some(LegDistance { legs, limit: *limit.get_ref(), min: f64::INFINITY, at: 0.0 }))
    }
}

/// The frames the two legs end at, with the names to report: `legs`, else the walking feet's
/// contact frames.
fn leg_ends(sc: &Scenario, model: &Model, limit: &toml::Spanned<f64>) -> Result<[(String, usize); 2], ScenarioError> {
    if let Some(legs) = &sc.spec.checks.legs {
        let frame = |n: &String| model.frame_id(n).map(|f| (n.clone(), f)).map_err(|_| sc.err_at(legs, format!("legs: unknown frame `{n}`")));
        return Ok([frame(&legs.get_ref()[0])?, frame(&legs.get_ref()[1])?]);
    }
    let Some(w) = &sc.spec.walking else {
        return Err(sc.err_at(limit, "min_leg_distance needs a [walking] section (its feet name the legs) or `legs = [frame, frame]`"));
    };
    let foot = |name: &toml::Spanned<String>| {
        let c = sc.spec.contacts.iter().find(|c| c.name.get_ref() == name.get_ref());
        let c = c.ok_or_else(|| sc.err_at(name, format!("unknown contact `{}`", name.get_ref())))?;
        Ok::<_, ScenarioError>((name.get_ref().clone(), crate::build::frame_id(sc, model, &c.frame)?))
    };
    Ok([foot(&w.get_ref().left)?, foot(&w.get_ref().right)?])
}

impl Monitor for LegDistance {
    fn observe(&mut self, k: &TickView<'_>) {
        for a in &self.legs[0] {
            let pa = se3_to_pose(&(k.data.oMi[a.joint] * a.placement));
            for b in &self.legs[1] {
                let pb = se3_to_pose(&(k.data.oMi[b.joint] * b.placement));
                if let Ok(d) = parry3d_f64::query::distance(&pa, a.shape.as_ref(), &pb, b.shape.as_ref())
                    && d.distance < self.min
                {
                    self.min = d.distance;
                    self.at = k.t;
                }
            }
        }
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        s.min_leg_distance = Some((self.min, self.at));
        s.checks.push(CheckResult {
            name: "min_leg_distance".into(),
            passed: self.min >= self.limit,
            detail: format!("legs at least {:.1} mm apart (≥ {:.1} mm), closest at t = {:.3} s", self.min * 1e3, self.limit * 1e3, self.at),
        });
        Ok(())
    }
}
