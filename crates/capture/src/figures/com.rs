//! `com.svg`: the CoM and capture-point ground traces (x–y) with the support polygon at the
//! start, after each contact change and at the end, coloured by time (thesis Fig. 4.41).
use serde_json::Value;

use super::data;
use super::draw::{Figure, Item, Mark, Marker, Panel, Rgb, Style, BLACK_, RED};
use crate::error::Result;
use crate::reader::LogReader;

/// Polygons drawn with a legend entry each; more share one entry.
const FEW: usize = 8;

/// The figure, `None` without CoM data.
pub fn figure(log: &LogReader) -> Result<Option<Figure>> {
    let st = data::topic(log, crate::topics::STATE)?;
    let (t, com) = data::traces(&st, "com");
    if com.is_empty() {
        return Ok(None);
    }
    let (_, cp) = data::traces(&st, "cp");
    let mut items = polygons(&st, &data::events(log)?);
    items.push(Item::new(Mark::Line(com.clone()), Style::line(BLACK_, 1.6), "CoM"));
    if !cp.is_empty() {
        items.push(Item::new(Mark::Line(cp), Style::line(RED, 1.0).alpha(0.9), "capture point"));
    }
    let (first, last) = (com[0], com[com.len() - 1]);
    items.push(Item::new(Mark::Points(vec![first], Marker::Ring), Style::line(BLACK_, 4.0), format!("CoM start (t = {:.2} s)", t[0])));
    items.push(Item::new(Mark::Points(vec![last], Marker::Square), Style::line(BLACK_, 3.0), format!("CoM end (t = {:.2} s)", t[t.len() - 1])));
    let panel = Panel { x_label: "x [m]".into(), y_label: "y [m]".into(), items, equal_aspect: true, ..Default::default() };
    Ok(Some(Figure::single(data::title(log, "CoM and capture point on the ground")?, panel)))
}

/// The support polygons to draw: the first, the one of the tick after each contact change,
/// the last; one identical to the polygon drawn before it is left out.
fn picks(st: &[(f64, Value)], events: &[data::Event]) -> Vec<(f64, Vec<(f64, f64)>)> {
    let polys: Vec<(f64, Vec<(f64, f64)>)> = st.iter().map(|(t, m)| (*t, data::points(m.get("support_polygon")))).collect();
    let have: Vec<usize> = (0..polys.len()).filter(|&i| !polys[i].1.is_empty()).collect();
    let (Some(&first), Some(&last)) = (have.first(), have.last()) else { return Vec::new() };
    let mut idx = vec![first];
    for e in events.iter().filter(|e| e.kind == "contact_added" || e.kind == "contact_removed") {
        let i = (polys.partition_point(|p| p.0 < e.t) + 1).min(polys.len() - 1);
        idx.extend(have.iter().find(|&&j| j >= i));
    }
    idx.push(last);
    idx.sort_unstable();
    idx.dedup();
    let mut kept: Vec<(f64, Vec<(f64, f64)>)> = Vec::new();
    for i in idx {
        if kept.last().is_none_or(|k| !same(&k.1, &polys[i].1)) {
            kept.push(polys[i].clone());
        }
    }
    kept
}

fn same(a: &[(f64, f64)], b: &[(f64, f64)]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p.0 - q.0).abs() <= 1e-8 + 1e-5 * q.0.abs() && (p.1 - q.1).abs() <= 1e-8 + 1e-5 * q.1.abs())
}

fn polygons(st: &[(f64, Value)], events: &[data::Event]) -> Vec<Item> {
    let kept = picks(st, events);
    let (Some(t0), Some(t1)) = (kept.first().map(|k| k.0), kept.last().map(|k| k.0)) else { return Vec::new() };
    let span = (t1 - t0).max(1e-9);
    let few = kept.len() <= FEW;
    let mut items = Vec::new();
    for (k, (t, p)) in kept.iter().enumerate() {
        let c = viridis(0.85 * (t - t0) / span);
        items.push(Item::plain(Mark::Fill(p.clone()), Style::line(c, 1.0).alpha(0.07)));
        let label = if few { Some(format!("support polygon, t = {t:.2} s")) } else { (k == 0).then(|| format!("support polygons, {t0:.2} s (purple) to {t1:.2} s (green)")) };
        items.push(Item { mark: Mark::Line(data::closed(p)), style: Style::line(c, 1.4), label });
    }
    items
}

/// The viridis colour map at s ∈ [0, 1] (piecewise linear through five of its colours).
fn viridis(s: f64) -> Rgb {
    const STOPS: [Rgb; 5] = [(68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (253, 231, 37)];
    let x = s.clamp(0.0, 1.0) * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}
