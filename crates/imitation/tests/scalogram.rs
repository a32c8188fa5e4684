//! The frequency analysis (§4.2.4, Fig. 4.16) on signals whose answer is known: the wavelet has
//! unit norm and four vanishing moments, a sine peaks at the scale `ν f_s / f`, a burst is found
//! where and at the frequency it was put, and a copy that keeps the burst is not flagged.
use osid_imitation::scalogram::*;
use std::f64::consts::TAU;

#[test]
fn the_wavelet_has_unit_norm_and_vanishing_moments() {
    let h = 1e-3;
    let ts: Vec<f64> = (-8000..=8000).map(|k| k as f64 * h).collect();
    let norm: f64 = ts.iter().map(|&t| gaus4(t).powi(2)).sum::<f64>() * h;
    assert!((norm - 1.0).abs() < 1e-10, "{norm}");
    for p in 0..4 {
        let m: f64 = ts.iter().map(|&t| t.powi(p) * gaus4(t)).sum::<f64>() * h;
        assert!(m.abs() < 1e-10, "moment {p}: {m}");
    }
    // A cubic trend leaves no coefficient further than the support (6a) from the ends.
    let x: Vec<f64> = (0..2000).map(|n| 1.0 + 0.1 * n as f64 - 1e-4 * (n as f64).powi(2) + 1e-8 * (n as f64).powi(3)).collect();
    let w = Scalogram::new(&x, 100.0, &[10.0, 30.0]).unwrap();
    for s in 0..2 {
        let c = (6.0 * w.scales[s]) as usize;
        let inner = w.row(s)[c..2000 - c].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(inner < 1e-8, "scale {s}: {inner}");
    }
}

#[test]
fn a_sine_peaks_at_its_scale_and_the_thesis_scale_converts() {
    let fs = 200.0;
    for f in [0.8, 2.65, 6.0] {
        let x: Vec<f64> = (0..4000).map(|n| (TAU * f * n as f64 / fs).sin()).collect();
        let scales = scales_for(fs, 0.5 * f, 2.0 * f, 201).unwrap();
        let w = Scalogram::new(&x, fs, &scales).unwrap();
        let energy = |s: usize| w.local_energy(s)[2000];
        let best = (0..scales.len()).max_by(|&i, &j| energy(i).total_cmp(&energy(j))).unwrap();
        assert!((w.frequency(best) / f - 1.0).abs() < 0.01, "{f} Hz peaks at {} Hz", w.frequency(best));
    }
    // The thesis's knee (Fig. 4.16): a = 36 at 200 Hz is 2.65 Hz here, 2.78 Hz by fs·0.5/a.
    let w = Scalogram::new(&[0.0; 10], 200.0, &[36.0]).unwrap();
    assert!((w.frequency(0) - 2.653).abs() < 1e-3, "{}", w.frequency(0));
}

/// One second of a 3 Hz sine of amplitude `amp` from 2 s, over 6 s at 100 Hz, on a slow sway.
fn burst(amp: f64) -> Vec<f64> {
    (0..600)
        .map(|n| {
            let t = n as f64 / 100.0;
            let on = (2.0..3.0).contains(&t) as u8 as f64;
            0.2 * (TAU * 0.25 * t).sin() + on * amp * (TAU * 3.0 * t).sin()
        })
        .collect()
}

#[test]
fn a_smoothed_burst_is_found_where_and_at_the_frequency_it_was() {
    let fs = 100.0;
    let scales = scales_for(fs, 0.5, 10.0, 60).unwrap();
    let demo = burst(0.05);
    // The robot keeps the sway and 30 % of the burst.
    let lost = lost_oscillations(&demo, &burst(0.015), fs, &scales, &Detection::default()).unwrap();
    eprintln!("{lost:?}");
    assert_eq!(lost.len(), 1, "{lost:?}");
    let l = lost[0];
    assert!(l.start > 1.8 && l.start < 2.2 && l.end > 2.8 && l.end < 3.2, "{l:?}");
    assert!((l.frequency / 3.0 - 1.0).abs() < 0.08 && (l.kept - 0.3).abs() < 0.03, "{l:?}");
    // Keeping 90 % of it is not a loss; nor is a robot that keeps all and lags by 30 ms.
    assert!(lost_oscillations(&demo, &burst(0.045), fs, &scales, &Detection::default()).unwrap().is_empty());
    let mut lagged = vec![0.0; 3];
    lagged.extend_from_slice(&demo[..597]);
    let lag = lost_oscillations(&demo, &lagged, fs, &scales, &Detection::default()).unwrap();
    assert!(lag.is_empty(), "{lag:?}");
}

#[test]
fn bad_signals_are_errors() {
    assert!(Scalogram::new(&[], 100.0, &[3.0]).is_err());
    assert!(Scalogram::new(&[0.0, f64::NAN], 100.0, &[3.0]).is_err());
    assert!(Scalogram::new(&[0.0; 4], 0.0, &[3.0]).is_err());
    assert!(Scalogram::new(&[0.0; 4], 100.0, &[-1.0]).is_err());
    assert!(scales_for(100.0, 5.0, 1.0, 10).is_err());
    let e = lost_oscillations(&[0.0; 4], &[0.0; 5], 100.0, &[3.0], &Detection::default()).unwrap_err();
    assert!(e.to_string().contains("4 samples"), "{e}");
}

