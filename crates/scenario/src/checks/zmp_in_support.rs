//! `zmp_in_support`: the ZMP of the plant's contact forces (centre of pressure on the ground)
//! inside the support polygon — the convex hull of the soles of the walking feet whose body
//! carries a sensed vertical force — by `margin`, on at least `min_fraction` of the ticks. A
//! tick with no loaded sole (a flight, a fall) counts as outside. For a plant that senses no
//! contact the controller's forces stand in.
use super::{Monitor, RunEnd, TickView};
use crate::error::ScenarioError;
use crate::metrics;
use crate::session::{CheckResult, RunSummary};
use crate::spec::Scenario;
use nalgebra::Vector3;
use osid_rbd::Model;

pub struct ZmpInSupport {
    /// Per foot: sole frame, its body's joint, the sole's corners (frame coordinates).
    feet: Vec<(usize, usize, [Vector3<f64>; 4])>,
    min_fraction: f64,
    margin: f64,
    inside: usize,
    ticks: usize,
    min: f64,
    min_force: f64,
    pts: Vec<Vector3<f64>>,
    poly: Vec<[f64; 3]>,
}

impl ZmpInSupport {
    pub fn new(sc: &Scenario, model: &Model) -> Result<Option<ZmpInSupport>, ScenarioError> {
        let Some(chk) = &sc.spec.checks.zmp_in_support else { return Ok(None) };
        let Some(w) = &sc.spec.walking else {
            return Err(sc.err_at(chk, "zmp_in_support needs a [walking] section (its feet make the support polygon)"));
        };
        let mut feet = vec![];
        for name in [&w.get_ref().left, &w.get_ref().right] {
            let c = sc.spec.contacts.iter().find(|c| c.name.get_ref() == name.get_ref());
            let c = c.ok_or_else(|| sc.err_at(name, format!("unknown contact `{}`", name.get_ref())))?;
            let f = crate::build::frame_id(sc, model, &c.frame)?;
            let s = c.size.unwrap_or([0.0, 0.0]);
            let e = crate::walk::landing::corners(s[0], s[1]).map(|p| Vector3::new(p[0], p[1], 0.0));
            feet.push((f, model.frames[f].parent_joint, e));
        }
        let c = chk.get_ref();
        let min_force = 0.01 * model.total_mass() * 9.81;
        let (pts, poly) = (Vec::with_capacity(8), Vec::with_capacity(8));
        Ok(Some(ZmpInSupport { feet, min_fraction: c.min_fraction, margin: c.margin, inside: 0, ticks: 0, min: f64::INFINITY, min_force, pts, poly }))
    }

    /// The ZMP of the sensed contacts (vertical normals), or of the controller's forces.
    fn zmp(k: &TickView<'_>) -> Option<[f64; 2]> {
        if k.sensed.is_empty() {
            return metrics::zmp_from_controller(&k.out.contacts).map(|z| [z[0], z[1]]);
        }
        let (mut sx, mut sy, mut w) = (0.0, 0.0, 0.0);
        for c in k.sensed.iter().filter(|c| c.normal.z.abs() > 0.9) {
            sx += c.point.x * c.force.z;
            sy += c.point.y * c.force.z;
            w += c.force.z;
        }
        (w > 1.0).then(|| [sx / w, sy / w])
    }
}

impl Monitor for ZmpInSupport {
    fn observe(&mut self, k: &TickView<'_>) {
        self.pts.clear();
        for (f, joint, e) in &self.feet {
            let loaded = if k.sensed.is_empty() { true } else { k.touching.0.iter().filter(|(j, _)| j == joint).map(|(_, fz)| fz).sum::<f64>() > self.min_force };
            if loaded {
                let m = osid_rbd::frame_placement(k.model, k.data, *f);
                self.pts.extend(e.iter().map(|p| m.act_point(p)));
            }
        }
        metrics::support_polygon_into(self.pts.iter(), &mut self.poly);
        let m = Self::zmp(k).map_or(f64::NEG_INFINITY, |z| metrics::signed_margin(&self.poly, z));
        let m = if m.is_nan() { f64::NEG_INFINITY } else { m };
        self.min = self.min.min(m);
        self.ticks += 1;
        self.inside += (m >= self.margin) as usize;
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        let frac = if self.ticks == 0 { 0.0 } else { self.inside as f64 / self.ticks as f64 };
        s.zmp_inside_fraction = Some(frac);
        s.min_zmp_margin = Some(self.min);
        s.checks.push(CheckResult {
            name: "zmp_in_support".into(),
            passed: frac >= self.min_fraction,
            detail: format!(
                "plant ZMP inside the soles' polygon by {:.1} mm on {:.2} % of {} ticks (≥ {:.1} %), min margin {:.1} mm",
                self.margin * 1e3, frac * 100.0, self.ticks, self.min_fraction * 100.0, self.min * 1e3
            ),
        });
        Ok(())
    }
}
