//! What a run reports: the summary (measures, checks, log statistics) and its text, the
//! per-tick history, progress.
use osid_capture as cap;
use std::collections::BTreeMap;

/// Per-tick arrays kept when [`SessionOptions::keep_history`] is set.
#[derive(Clone, Debug, Default)]
pub struct History {
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub v: Vec<Vec<f64>>,
    pub tau: Vec<Vec<f64>>,
    pub com: Vec<[f64; 3]>,
    pub base_height: Vec<f64>,
    pub total_us: Vec<f64>,
    /// Error norm per task name (NaN while the task is absent).
    pub task_error: BTreeMap<String, Vec<f64>>,
    /// Controller vertical force per contact name (NaN while absent).
    pub contact_fz: BTreeMap<String, Vec<f64>>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct CheckResult {
    pub name: String,
    pub passed: bool,
    pub detail: String,
}

/// What a run achieved.
#[derive(Clone, Debug, Default)]
pub struct RunSummary {
    pub scenario: String,
    pub ticks: usize,
    pub t_end: f64,
    pub steps_fired: usize,
    pub steps_total: usize,
    /// Why the run ended early (fall, timeout with the infeasible task, solver error).
    pub failure: Option<String>,
    /// Task still infeasible when a timed-out step gave up: (task, level, slack norm).
    pub infeasible: Vec<(String, i32, f64)>,
    pub checks: Vec<CheckResult>,
    pub median_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
    pub final_task_error: BTreeMap<String, f64>,
    pub min_base_height: f64,
    /// Horizontal displacement of the slip frames from their initial position, max over the run.
    pub max_slip: BTreeMap<String, f64>,
    /// Smallest controller normal force over the run (N).
    pub min_normal_force: f64,
    /// Largest tick-to-tick change of a contact's total normal force (controller, N), and which
    /// contact and when.
    pub max_force_jump: f64,
    pub force_jump_at: Option<(String, f64)>,
    /// The plant's normal force on an added contact's body above the controller's, largest over
    /// the second after each addition (N), which contact and when; and the largest sensed normal
    /// force on such a body in those windows (N). Zero for a plant that senses no contacts.
    pub max_contact_transient: f64,
    pub contact_transient_at: Option<(String, f64)>,
    pub max_contact_sensed_peak: f64,
    /// Smallest normal force the plant sensed (N; `None` for a plant that senses no contacts).
    pub min_sensed_normal_force: Option<f64>,
    /// Largest joint-limit violation (rad, 0 = none).
    pub max_limit_violation: f64,
    /// The HQP solver's active-set iterations: the most in one tick, and the ticks that ended
    /// at its iteration cap (best-effort solutions, status `IterationLimit`).
    pub max_iterations: usize,
    pub iteration_limit_ticks: usize,
    /// Simulator contacts by frame on the last tick (vertical force, N).
    pub final_contact_fz: BTreeMap<String, f64>,
    /// Controller vertical force per active contact on the last tick (N).
    pub final_controller_fz: BTreeMap<String, f64>,
    /// With `[checks.load_sharing]`: each considered contact's share of the weight at the end
    /// (simulator vertical force on its body, averaged over the check's window, / m·g).
    pub load_share: BTreeMap<String, f64>,
    /// With `[checks.com_in_support]`: the smallest margin of the CoM's ground projection inside
    /// the support polygon over the run (m, negative = outside), and when it first went below the
    /// check's margin.
    pub min_com_support_margin: Option<f64>,
    pub com_left_support_at: Option<f64>,
    /// With `[[checks.final_frame]]`: each frame's final world position and the simulator's
    /// vertical contact force on its body (N).
    pub final_frames: BTreeMap<String, ([f64; 3], f64)>,
    /// Largest simulator contact force on a body that is no declared contact's body (N), with
    /// that body's joint name and the time (`max_unplanned_force` check).
    pub max_unplanned_force: f64,
    pub unplanned_contact: Option<(String, f64)>,
    pub log: Option<cap::RecordStats>,
    pub dropped_frames: u64,
    /// With `[walking]`: steps, landings by case, slip, velocity tracking, stop.
    pub walking: Option<crate::walk::WalkingReport>,
    /// With `[stepping]`: the capture-point step's timings (§4.5.2).
    pub stepping: Option<crate::stepping::StepReport>,
    /// With `[imitation]`: the retargeting's and the closed loop's tracking errors (§4.2).
    pub imitation: Option<crate::imitation::ImitationReport>,
    /// With `zmp_in_support`: the fraction of ticks with the plant's ZMP inside the support
    /// polygon by the margin, and the smallest margin (m, negative = outside).
    pub zmp_inside_fraction: Option<f64>,
    pub min_zmp_margin: Option<f64>,
    /// With `min_leg_distance`: the smallest distance between the legs' collision shapes (m) and when.
    pub min_leg_distance: Option<(f64, f64)>,
}

impl RunSummary {
    pub fn passed(&self) -> bool {
        self.failure.is_none() && self.checks.iter().all(|c| c.passed)
    }

    /// A human-readable report.
    pub fn report(&self) -> String {
        let mut s = format!(
            "{}: {} ticks, t = {:.3} s, timeline {}/{} steps, tick median {:.0} µs, p99 {:.0} µs, max {:.0} µs\n",
            self.scenario, self.ticks, self.t_end, self.steps_fired, self.steps_total, self.median_us, self.p99_us, self.max_us
        );
        s += &format!(
            "  min base height {:.4} m, min normal force {:.3} N, max force jump {:.2} N/tick, max limit violation {:.2e} rad\n",
            self.min_base_height, self.min_normal_force, self.max_force_jump, self.max_limit_violation
        );
        if let Some((n, t)) = &self.contact_transient_at {
            s += &format!("  contact addition: plant {:.1} N above the controller on {n} at t = {t:.3} s (peak sensed {:.1} N)\n", self.max_contact_transient, self.max_contact_sensed_peak);
        }
        s += &format!("  solver: max {} iterations in a tick, {} ticks at the iteration cap\n", self.max_iterations, self.iteration_limit_ticks);
        for (k, v) in &self.final_task_error {
            s += &format!("  task {k}: final error {v:.3e}\n");
        }
        for (k, v) in &self.max_slip {
            s += &format!("  slip {k}: {:.2} mm\n", v * 1e3);
        }
        if !self.final_contact_fz.is_empty() {
            let parts: Vec<_> = self.final_contact_fz.iter().map(|(k, v)| format!("{k} {v:.1} N")).collect();
            s += &format!("  final contact forces (simulator): {}\n", parts.join(", "));
        }
        if !self.final_controller_fz.is_empty() {
            let parts: Vec<_> = self.final_controller_fz.iter().map(|(k, v)| format!("{k} {v:.1} N")).collect();
            s += &format!("  final contact forces (controller): {}\n", parts.join(", "));
        }
        if !self.load_share.is_empty() {
            let parts: Vec<_> = self.load_share.iter().map(|(k, v)| format!("{k} {:.1} %", v * 100.0)).collect();
            s += &format!("  final weight shares (simulator): {}\n", parts.join(", "));
        }
        for (k, (p, fz)) in &self.final_frames {
            s += &format!("  final {k}: ({:.4}, {:.4}, {:.4}) m, contact force {fz:.1} N\n", p[0], p[1], p[2]);
        }
        if let Some((b, t)) = &self.unplanned_contact {
            s += &format!("  largest unplanned contact: {:.1} N on {b} at t = {t:.3} s\n", self.max_unplanned_force);
        }
        if let Some(m) = self.min_com_support_margin {
            s += &format!("  CoM support margin: min {:.1} mm", m * 1e3);
            match self.com_left_support_at {
                Some(t) => s += &format!(", left the support polygon at t = {t:.3} s\n"),
                None => s += "\n",
            }
        }
        if let Some(w) = &self.walking {
            for l in w.lines() {
                s += &format!("  {l}\n");
            }
        }
        if let Some(st) = &self.stepping {
            s += &format!("  {}\n", st.line());
        }
        for c in &self.checks {
            s += &format!("  check {:<28} {}  {}\n", c.name, if c.passed { "ok  " } else { "FAIL" }, c.detail);
        }
        if let Some(l) = &self.log {
            s += &format!("  log: {} ticks, {} messages, {} bytes, {} dropped\n", l.ticks, l.messages, l.bytes, l.dropped);
        }
        if let Some(f) = &self.failure {
            s += &format!("  FAILED: {f}\n");
        }
        s
    }
}

/// Progress of a run, handed to the progress callback about 100 times per run.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub tick: usize,
    pub ticks: usize,
    pub t: f64,
}

