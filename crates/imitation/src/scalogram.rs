//! Frequency analysis of an imitated motion (§4.2.4, Fig. 4.16): the posture task's PD acts as a
//! low-pass filter and smooths out the fast oscillations of `q*(t)`; a scalogram of the
//! demonstrated trajectory beside the robot's shows when, and at which frequency, it did.
//!
//! The continuous wavelet transform of a signal `x` sampled at `f_s`, with the 4th derivative of
//! a Gaussian (the thesis's wavelet),
//! ```text
//! ψ(t) = C (16t⁴ − 48t² + 12) e^{−t²},   C = (105 √(π/2))^{−1/2}   (‖ψ‖₂ = 1)
//! W(a, b) = a^{−1/2} Σₙ xₙ ψ((n − b) / a)          (a, b in samples; zero outside the signal)
//! ```
//! `ψ` is even and has four vanishing moments, so offsets and trends up to cubic do not show.
//! A sine of frequency `f` gives `|W|` largest at `a = ν f_s / f` with `ν = 3 / (2π) ≈ 0.477`
//! (`ψ̂(ω) ∝ ω⁴ e^{−ω²/4}`, and `a^{1/2} ψ̂(aω)` peaks at `aω = 3`): [`Scalogram::frequency`]
//! converts with it. The thesis converts with `f = f_s f_w / a`, `f_w = 0.5` (a wavelet toolbox's
//! centre frequency), 5 % higher: its scale `a = 36` at 200 Hz is 2.78 Hz that way and 2.65 Hz
//! this way (it reports 2.7 Hz). Coefficients within `√2 a` samples of either end mix in the
//! zeros beyond the signal (the cone of influence, [`Scalogram::cone`]).
//!
//! [`lost_oscillations`] compares the demonstration's amplitude with the robot's, scale by scale
//! (from the envelope `⟨W²⟩`, so a phase lag does not count), and
//! returns the time windows where the demonstration has a strong oscillation the robot keeps
//! too little of: where to add an operational task (§4.2.2's editing).
use crate::error::{ImitationError, Result};

/// `ν`: a sine of frequency `f` peaks at scale `a = ν f_s / f` (module doc).
pub const PEAK: f64 = 3.0 / std::f64::consts::TAU;

/// `|ψ̂(3)| = C · 3⁴ √π e^{−9/4}`: a sine of amplitude `A` at scale `a`'s frequency has
/// coefficients of amplitude `K A √a`.
fn peak_gain() -> f64 {
    let c = 1.0 / (105.0 * std::f64::consts::FRAC_PI_2.sqrt()).sqrt();
    c * 81.0 * std::f64::consts::PI.sqrt() * (-2.25f64).exp()
}

/// The wavelet `ψ(t)`, the 4th derivative of `e^{−t²}`, of unit L² norm.
pub fn gaus4(t: f64) -> f64 {
    let c = 1.0 / (105.0 * std::f64::consts::FRAC_PI_2.sqrt()).sqrt();
    let t2 = t * t;
    c * (16.0 * t2 * t2 - 48.0 * t2 + 12.0) * (-t2).exp()
}

/// `W(a, b)` for each scale `a` and sample `b`.
#[derive(Clone, Debug, PartialEq)]
pub struct Scalogram {
    /// Sampling rate `f_s` (Hz).
    pub fs: f64,
    /// Scales `a` (samples).
    pub scales: Vec<f64>,
    /// Samples per scale.
    pub len: usize,
    /// `W(a_s, b)` at `s · len + b`.
    pub coefficients: Vec<f64>,
}

impl Scalogram {
    /// The transform of `signal` (module doc). Errors: an empty or non-finite signal, a rate or
    /// a scale that is not finite and positive.
    pub fn new(signal: &[f64], fs: f64, scales: &[f64]) -> Result<Scalogram> {
        check(signal, fs, scales)?;
        let n = signal.len();
        let mut coefficients = vec![0.0; n * scales.len()];
        for (s, &a) in scales.iter().enumerate() {
            let half = (6.0 * a).ceil() as usize;
            let taps: Vec<f64> = (0..=2 * half).map(|k| gaus4((k as f64 - half as f64) / a) / a.sqrt()).collect();
            let row = &mut coefficients[s * n..(s + 1) * n];
            for (b, w) in row.iter_mut().enumerate() {
                let (lo, hi) = (b.saturating_sub(half), (b + half).min(n - 1));
                *w = (lo..=hi).map(|m| signal[m] * taps[m + half - b]).sum();
            }
        }
        Ok(Scalogram { fs, scales: scales.to_vec(), len: n, coefficients })
    }

    /// `W(a_s, b)`.
    pub fn at(&self, s: usize, b: usize) -> f64 {
        self.coefficients[s * self.len + b]
    }

    /// The row of scale `s`.
    pub fn row(&self, s: usize) -> &[f64] {
        &self.coefficients[s * self.len..(s + 1) * self.len]
    }

    /// The frequency (Hz) of the sine whose `|W|` peaks at scale `s`.
    pub fn frequency(&self, s: usize) -> f64 {
        PEAK * self.fs / self.scales[s]
    }

    /// Samples at each end inside scale `s`'s cone of influence: `√2 a`, where the zeros beyond
    /// the signal weigh `e⁻²` of the wavelet's energy (`ψ² ∝ e^{−2t²}`).
    pub fn cone(&self, s: usize) -> usize {
        (std::f64::consts::SQRT_2 * self.scales[s]).ceil() as usize
    }

    /// The envelope `⟨W²⟩` of scale `s`: `W²` averaged with a Gaussian window of `σ = 2a/3`
    /// samples (truncated at 3σ, renormalized at the ends). A real wavelet's `W` oscillates with
    /// the signal's phase; averaged so, a sine within a factor 2 of the scale's frequency leaves
    /// a ripple below `e⁻²` of its mean (`e⁻⁸` at the scale's own frequency).
    pub fn local_energy(&self, s: usize) -> Vec<f64> {
        let sigma = 2.0 * self.scales[s] / 3.0;
        let half = (3.0 * sigma).ceil() as usize;
        let window: Vec<f64> = (0..=2 * half).map(|k| (-0.5 * ((k as f64 - half as f64) / sigma).powi(2)).exp()).collect();
        let row = self.row(s);
        (0..row.len())
            .map(|b| {
                let (lo, hi) = (b.saturating_sub(half), (b + half).min(row.len() - 1));
                let (num, den) = (lo..=hi).fold((0.0, 0.0), |(n, d), m| {
                    let w = window[m + half - b];
                    (n + w * row[m] * row[m], d + w)
                });
                num / den
            })
            .collect()
    }
}

impl Scalogram {
    /// The envelope as an amplitude in the signal's units: `√(2⟨W²⟩ / a) / K`, the amplitude of
    /// the sine at scale `s`'s frequency with that envelope. Unlike `W²`, which grows with `a`
    /// for the same amplitude, it compares across scales.
    pub fn amplitude(&self, s: usize) -> Vec<f64> {
        let (a, k) = (self.scales[s], peak_gain());
        self.local_energy(s).into_iter().map(|e| (2.0 * e / a).sqrt() / k).collect()
    }
}

/// `count` scales, evenly spaced in log, whose frequencies span `[f_lo, f_hi]` at rate `fs`.
pub fn scales_for(fs: f64, f_lo: f64, f_hi: f64, count: usize) -> Result<Vec<f64>> {
    let ok = |x: f64| x.is_finite() && x > 0.0;
    if !(ok(fs) && ok(f_lo) && ok(f_hi) && f_lo < f_hi && count >= 2) {
        return Err(ImitationError::Analysis(format!("scales for {f_lo}..{f_hi} Hz at {fs} Hz ({count}): need 0 < f_lo < f_hi, fs > 0, count ≥ 2")));
    }
    let (a_hi, a_lo) = (PEAK * fs / f_lo, PEAK * fs / f_hi);
    Ok((0..count).map(|k| a_lo * (a_hi / a_lo).powf(k as f64 / (count - 1) as f64)).collect())
}

/// When an oscillation counts as lost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// The demonstration's amplitude at the sample is at least this fraction of its largest.
    pub significance: f64,
    /// The robot keeps less than this fraction of the demonstration's amplitude (`√(E/E*)`).
    pub kept_below: f64,
    /// Windows shorter than this (s) are dropped.
    pub min_duration: f64,
}

impl Default for Detection {
    fn default() -> Self {
        Detection { significance: 0.25, kept_below: 0.7, min_duration: 0.2 }
    }
}

/// A time window where the robot lost an oscillation of the demonstration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LostOscillation {
    /// From and to (s, from the signals' first sample).
    pub start: f64,
    pub end: f64,
    /// The scale (samples) and frequency (Hz) with the most demonstration energy in the window.
    pub scale: f64,
    pub frequency: f64,
    /// Over the window at that scale: the demonstration's RMS amplitude (the signal's units,
    /// [`Scalogram::amplitude`]), and the fraction of it the robot keeps, `√(Σ A² / Σ A*²)`.
    pub demo_amplitude: f64,
    pub kept: f64,
}

/// The windows where `robot` keeps less of `demo`'s oscillations than `detection` allows
/// (module doc): a sample is flagged at the strongest scale, outside that scale's cone of
/// influence, where the demonstration's amplitude is significant and the robot keeps too little
/// of it; consecutive flagged samples make a window.
pub fn lost_oscillations(demo: &[f64], robot: &[f64], fs: f64, scales: &[f64], detection: &Detection) -> Result<Vec<LostOscillation>> {
    if demo.len() != robot.len() {
        return Err(ImitationError::Analysis(format!("the demonstration has {} samples, the robot {}", demo.len(), robot.len())));
    }
    // Phase 1: both scalograms and their envelopes, as amplitudes.
    let (wd, wr) = (Scalogram::new(demo, fs, scales)?, Scalogram::new(robot, fs, scales)?);
    let ad: Vec<Vec<f64>> = (0..scales.len()).map(|s| wd.amplitude(s)).collect();
    let ar: Vec<Vec<f64>> = (0..scales.len()).map(|s| wr.amplitude(s)).collect();
    let n = demo.len();
    let valid = |s: usize, b: usize| b >= wd.cone(s) && b + wd.cone(s) < n;
    let top = (0..scales.len()).flat_map(|s| (0..n).filter(move |&b| valid(s, b)).map(move |b| (s, b))).map(|(s, b)| ad[s][b]).fold(0.0, f64::max);
    // Phase 2: per sample, the strongest significant scale the robot lost.
    let lost = |s: usize, b: usize| valid(s, b) && ad[s][b] >= detection.significance * top && ar[s][b] < detection.kept_below * ad[s][b];
    let flagged: Vec<Option<usize>> =
        (0..n).map(|b| (0..scales.len()).filter(|&s| top > 0.0 && lost(s, b)).max_by(|&i, &j| ad[i][b].total_cmp(&ad[j][b]))).collect();
    // Phase 3: windows of consecutive flagged samples, each summarized at the flagged scale with
    // the most demonstration power in it.
    let mut out = Vec::new();
    let mut b = 0;
    while b < n {
        if flagged[b].is_none() {
            b += 1;
            continue;
        }
        let start = b;
        while b < n && flagged[b].is_some() {
            b += 1;
        }
        if ((b - start) as f64) / fs < detection.min_duration {
            continue;
        }
        let power = |a: &Vec<Vec<f64>>, s: usize| a[s][start..b].iter().map(|x| x * x).sum::<f64>();
        let s = flagged[start..b].iter().flatten().copied().max_by(|&i, &j| power(&ad, i).total_cmp(&power(&ad, j))).unwrap();
        out.push(LostOscillation {
            start: start as f64 / fs,
            end: b as f64 / fs,
            scale: scales[s],
            frequency: wd.frequency(s),
            demo_amplitude: (power(&ad, s) / (b - start) as f64).sqrt(),
            kept: (power(&ar, s) / power(&ad, s)).sqrt(),
        });
    }
    Ok(out)
}

fn check(signal: &[f64], fs: f64, scales: &[f64]) -> Result<()> {
    if signal.is_empty() || !signal.iter().all(|x| x.is_finite()) {
        return Err(ImitationError::Analysis("the signal is empty or not finite".into()));
    }
    if !(fs.is_finite() && fs > 0.0) {
        return Err(ImitationError::Analysis(format!("sampling rate {fs} Hz: must be finite and > 0")));
    }
    if scales.is_empty() || !scales.iter().all(|a| a.is_finite() && *a > 0.0) {
        return Err(ImitationError::Analysis(format!("scales {scales:?}: need at least one, each finite and > 0")));
    }
    Ok(())
}
