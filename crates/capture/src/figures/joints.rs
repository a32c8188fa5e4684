//! `joints.svg`: joint positions normalized by their limits, (q − lower)/(upper − lower), with
//! the limits at 0 and 1 and the limit events marked (thesis Fig. 4.3). With many joints, the
//! few closest to a limit are drawn in colour, the others faint.
use serde_json::Value;
use std::collections::BTreeMap;

use super::data::{self, Event};
use super::draw::{grey, Dash, Figure, Item, LegendAt, Mark, Marker, Panel, Style, BLACK_, RED, TAB10};
use crate::error::Result;
use crate::reader::LogReader;

/// Joints drawn prominently when there are many.
const MAX_PROMINENT: usize = 6;

/// A joint's normalized trace and its smallest distance to a limit (fraction of the range).
struct Trace {
    name: String,
    q: Vec<(f64, f64)>,
    margin: f64,
}

/// The figure, `None` without joint states or joints with limits.
pub fn figure(log: &LogReader) -> Result<Option<Figure>> {
    let js = data::topic(log, crate::topics::JOINT_STATES)?;
    let names = joint_names(&js);
    let limits = limits(&data::model(log)?);
    let traces: Vec<Trace> = names.iter().filter_map(|n| limits.get(n).map(|l| trace(&js, n, *l))).collect();
    if traces.is_empty() {
        return Ok(None);
    }
    let events: Vec<Event> = data::events(log)?.into_iter().filter(|e| e.kind == "limit").collect();
    let (prominent, faint) = split(traces, &events);
    let shown = prominent.len() + faint.len();
    let skipped = names.len() - shown;
    let mut items = limit_bands();
    items.extend(faint_items(&faint));
    items.extend(prominent.iter().enumerate().map(|(k, tr)| Item::new(Mark::Line(tr.q.clone()), Style::line(TAB10[k % 10], 1.6), format!("{} (min. margin {:.1}% of range)", tr.name, 100.0 * tr.margin))));
    items.extend(event_marks(&events, &prominent, &faint));
    let note = format!("{shown} joints") + &if skipped > 0 { format!(" ({skipped} without limits not shown)") } else { String::new() };
    items.push(Item::new(Mark::Legend, Style::line((255, 255, 255), 1.0), note));
    let panel = Panel { x_label: "time [s]".into(), y_label: "normalized position (q − lower)/(upper − lower) [–]".into(), items, y_range: Some(y_range(&prominent, &faint)), legend: LegendAt::Outside, ..Default::default() };
    Ok(Some(Figure::single(data::title(log, "joint positions within their limits")?, panel)))
}

fn joint_names(js: &[(f64, Value)]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for n in js.iter().flat_map(|(_, m)| m.get("name").and_then(Value::as_array).into_iter().flatten()).filter_map(Value::as_str) {
        if !names.iter().any(|x| x == n) {
            names.push(n.to_string());
        }
    }
    names
}

/// The finite, non-empty limit ranges of the model's joints.
fn limits(model: &Value) -> BTreeMap<String, (f64, f64)> {
    let joints = model.get("joints").and_then(Value::as_array).cloned().unwrap_or_default();
    joints
        .iter()
        .filter_map(|j| {
            let (lo, hi) = (data::num(j.get("lower")), data::num(j.get("upper")));
            let name = j.get("name")?.as_str()?.to_string();
            (lo.is_finite() && hi.is_finite() && hi > lo).then_some((name, (lo, hi)))
        })
        .collect()
}

fn trace(js: &[(f64, Value)], name: &str, (lo, hi): (f64, f64)) -> Trace {
    let q: Vec<(f64, f64)> = js.iter().map(|(t, m)| (*t, (position(m, name) - lo) / (hi - lo))).collect();
    let margin = q.iter().map(|(_, x)| x.min(1.0 - x)).filter(|x| x.is_finite()).fold(f64::INFINITY, f64::min);
    Trace { name: name.to_string(), q, margin }
}

fn position(m: &Value, name: &str) -> f64 {
    let names = m.get("name").and_then(Value::as_array);
    let i = names.and_then(|a| a.iter().position(|n| n.as_str() == Some(name)));
    data::num(i.and_then(|i| m.get("position")?.get(i)))
}

/// The prominent traces (all when few; else those with limit events, then the smallest
/// margins), sorted by margin, and the faint rest.
fn split(mut traces: Vec<Trace>, events: &[Event]) -> (Vec<Trace>, Vec<Trace>) {
    traces.sort_by(|a, b| a.margin.total_cmp(&b.margin));
    if traces.len() <= MAX_PROMINENT + 2 {
        return (traces, Vec::new());
    }
    let hit = |t: &Trace| events.iter().any(|e| e.name == t.name);
    let (mut first, rest): (Vec<Trace>, Vec<Trace>) = traces.into_iter().partition(|t| hit(t));
    let mut faint = first.split_off(first.len().min(MAX_PROMINENT));
    let mut rest = rest.into_iter();
    while first.len() < MAX_PROMINENT {
        match rest.next() {
            Some(t) => first.push(t),
            None => break,
        }
    }
    faint.extend(rest);
    first.sort_by(|a, b| a.margin.total_cmp(&b.margin));
    (first, faint)
}

/// The limits: dashed lines at 0 and 1, named.
fn limit_bands() -> Vec<Item> {
    let line = Style::line(BLACK_, 1.1).dash(Dash::Dashed);
    vec![
        Item::plain(Mark::HLine(0.0), line),
        Item::plain(Mark::HLine(1.0), line),
        Item::plain(Mark::Text(f64::NAN, 1.0, "upper limit".into()), Style::line(BLACK_, 1.0)),
        Item::plain(Mark::Text(f64::NAN, 0.0, "lower limit".into()), Style::line(BLACK_, 1.0)),
    ]
}

fn faint_items(faint: &[Trace]) -> Vec<Item> {
    let style = Style::line(grey(0.55), 0.7).alpha(0.45);
    faint
        .iter()
        .enumerate()
        .map(|(k, t)| Item { mark: Mark::Line(t.q.clone()), style, label: (k == 0).then(|| format!("{} other joints", faint.len())) })
        .collect()
}

/// A cross at each limit event, on the joint's trace (at 1 when the joint is not drawn).
fn event_marks(events: &[Event], prominent: &[Trace], faint: &[Trace]) -> Vec<Item> {
    let on = |e: &Event| prominent.iter().chain(faint).find(|t| t.name == e.name).map(|t| interp(&t.q, e.t)).filter(|y| y.is_finite()).unwrap_or(1.0);
    let pts: Vec<(f64, f64)> = events.iter().map(|e| (e.t, on(e))).collect();
    if pts.is_empty() {
        return Vec::new();
    }
    vec![Item::new(Mark::Points(pts, Marker::Cross), Style::line(RED, 5.0), "limit event")]
}

/// Linear interpolation of a trace at t (its finite points only).
fn interp(q: &[(f64, f64)], t: f64) -> f64 {
    let f: Vec<&(f64, f64)> = q.iter().filter(|(_, y)| y.is_finite()).collect();
    let i = f.partition_point(|(x, _)| *x < t);
    match (i.checked_sub(1).and_then(|j| f.get(j)), f.get(i)) {
        (Some(a), Some(b)) if b.0 > a.0 => a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0),
        (_, Some(b)) => b.1,
        (Some(a), None) => a.1,
        _ => f64::NAN,
    }
}

/// At least [−0.05, 1.05], widened to the data.
fn y_range(prominent: &[Trace], faint: &[Trace]) -> (f64, f64) {
    let ys = prominent.iter().chain(faint).flat_map(|t| t.q.iter().map(|p| p.1)).filter(|y| y.is_finite());
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
    ((-0.05f64).min(lo - 0.03), 1.05f64.max(hi + 0.03))
}
