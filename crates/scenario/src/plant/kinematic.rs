//! Double integration of the controller's q̈ (no physics; the contacts hold by construction),
//! semi-implicit Euler: `v⁺ = v + h q̈`, `q⁺ = q ⊕ h v⁺`.
use super::{Command, Plant, PlantError, SensedContact, State};
use osid_rbd::Model;
use std::sync::Arc;

pub struct KinematicPlant {
    model: Arc<Model>,
    dt: f64,
    t: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    /// Workspace: `h v⁺` and the configuration before the step.
    hv: Vec<f64>,
    q_prev: Vec<f64>,
}

impl KinematicPlant {
    pub fn new(model: Arc<Model>, dt: f64, q: &[f64], v: &[f64]) -> KinematicPlant {
        KinematicPlant { dt, t: 0.0, q: q.to_vec(), v: v.to_vec(), hv: vec![0.0; v.len()], q_prev: q.to_vec(), model }
    }
}

impl Plant for KinematicPlant {
    fn state(&self) -> State<'_> {
        State { t: self.t, q: &self.q, v: &self.v }
    }
    fn contacts(&self) -> Option<&[SensedContact]> {
        None
    }
    fn step(&mut self, command: Command<'_>) -> Result<(), PlantError> {
        for (vi, a) in self.v.iter_mut().zip(command.qdd.iter()) {
            *vi += self.dt * a;
        }
        for (h, x) in self.hv.iter_mut().zip(&self.v) {
            *h = x * self.dt;
        }
        self.q_prev.copy_from_slice(&self.q);
        osid_rbd::integrate(&self.model, &self.q_prev, &self.hv, &mut self.q).map_err(osid_sim::SimError::from)?;
        self.t += self.dt;
        Ok(())
    }
}
