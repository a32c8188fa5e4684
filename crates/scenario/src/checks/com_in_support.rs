//! `[checks.com_in_support]`: the CoM's ground projection stays inside the support polygon of
//! the controller's contact points (of the named contacts, default all active) by at least
//! `margin` on every tick.
use super::{Monitor, RunEnd, TickView};
use crate::error::ScenarioError;
use crate::metrics;
use crate::session::{CheckResult, RunSummary};
use crate::spec::ChecksSpec;
use nalgebra::Vector3;

pub struct ComInSupport {
    contacts: Vec<String>,
    margin: f64,
    /// Smallest margin so far (m, negative = outside) and when it first went below `margin`.
    min: Option<f64>,
    left_at: Option<f64>,
    /// Reused polygon and points.
    poly: Vec<[f64; 3]>,
    pts: Vec<Vector3<f64>>,
}

impl ComInSupport {
    pub fn new(c: &ChecksSpec) -> Option<ComInSupport> {
        let cs = c.com_in_support.as_ref()?.get_ref();
        let contacts = cs.contacts.iter().map(|n| n.get_ref().clone()).collect();
        Some(ComInSupport { contacts, margin: cs.margin, min: None, left_at: None, poly: Vec::with_capacity(64), pts: Vec::with_capacity(64) })
    }
}

impl Monitor for ComInSupport {
    fn observe(&mut self, k: &TickView<'_>) {
        self.pts.clear();
        for c in k.out.contacts.iter().filter(|c| self.contacts.is_empty() || self.contacts.contains(&c.name)) {
            self.pts.extend(c.points.iter().copied());
        }
        metrics::support_polygon_into(self.pts.iter(), &mut self.poly);
        let com = k.data.com[0];
        let mut m = metrics::signed_margin(&self.poly, [com.x, com.y]);
        if m.is_nan() {
            m = f64::NEG_INFINITY; // a non-finite state is not "inside"
        }
        self.min = Some(self.min.map_or(m, |x| x.min(m)));
        if m < self.margin && self.left_at.is_none() {
            self.left_at = Some(k.t);
        }
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        s.min_com_support_margin = self.min;
        s.com_left_support_at = self.left_at;
        let margin = self.margin;
        let m = s.min_com_support_margin.unwrap_or(f64::NEG_INFINITY);
        s.checks.push(CheckResult {
            name: "CoM in the support polygon".into(),
            passed: m >= margin,
            detail: match s.com_left_support_at {
                Some(t) => format!("min margin {:.1} mm (≥ {:.1} mm), lost at t = {t:.3} s", m * 1e3, margin * 1e3),
                None => format!("min margin {:.1} mm (≥ {:.1} mm)", m * 1e3, margin * 1e3),
            },
        });
        Ok(())
    }
}
