//! `forces.svg`: the vertical force of each contact, as the controller commanded it (solid)
//! and as the simulator measured it (dashed, in the colour of the contact it belongs to), their
//! sum, m·g, and the contact changes (thesis Fig. 4.4).
use serde_json::Value;

use super::data::{self, G};
use super::draw::{grey, Dash, Figure, Item, Mark, Panel, Style, BLACK_, TAB10};
use crate::error::Result;
use crate::reader::LogReader;

type Series = Vec<(f64, f64)>;

/// The figure, `None` without contact forces.
pub fn figure(log: &LogReader) -> Result<Option<Figure>> {
    let msgs = data::topic(log, crate::topics::CONTACTS)?;
    let (ctrl, sim) = (data::names(&msgs, "controller"), data::names(&msgs, "sim"));
    if ctrl.is_empty() && sim.is_empty() {
        return Ok(None);
    }
    let series: Vec<(String, Series)> = ctrl.iter().map(|c| (c.clone(), data::filled(&msgs, &["controller", c, "fz"]))).collect();
    let mut items: Vec<Item> = series.iter().enumerate().map(|(k, (c, s))| Item::new(Mark::Line(s.clone()), Style::line(TAB10[k % 10], 1.5), format!("{c} (controller)"))).collect();
    if series.len() > 1 {
        items.push(Item::new(Mark::Line(sum(&series)), Style::line(BLACK_, 0.8).alpha(0.5), "sum (controller)"));
    }
    items.extend(simulated(&msgs, &sim, &series));
    if let Some(mass) = data::model(log)?.get("mass").and_then(Value::as_f64).filter(|m| *m > 0.0) {
        items.push(Item::new(Mark::HLine(mass * G), Style::line(BLACK_, 1.0).dash(Dash::Dotted), format!("m·g = {:.0} N", mass * G)));
    }
    items.extend(contact_changes(&data::events(log)?));
    let panel = Panel { x_label: "time [s]".into(), y_label: "vertical force fz [N]".into(), items, ..Default::default() };
    Ok(Some(Figure::single(data::title(log, "vertical contact forces")?, panel)))
}

/// The controller's total vertical force (absent contacts count 0).
fn sum(series: &[(String, Series)]) -> Series {
    let t: Vec<f64> = series[0].1.iter().map(|p| p.0).collect();
    t.iter().enumerate().map(|(i, &t)| (t, series.iter().map(|(_, s)| s.get(i).map(|p| p.1).filter(|f| f.is_finite()).unwrap_or(0.0)).sum())).collect()
}

/// The simulator's bodies, dashed, in the colour of the controller contact they match.
fn simulated(msgs: &[(f64, Value)], sim: &[String], ctrl: &[(String, Series)]) -> Vec<Item> {
    let mut next = ctrl.len();
    sim.iter()
        .map(|b| {
            let fz = data::filled(msgs, &["sim", b, "fz"]);
            let k = matching(b, &fz, ctrl).unwrap_or_else(|| {
                next += 1;
                next - 1
            });
            Item::new(Mark::Line(fz), Style::line(TAB10[k % 10], 1.2).dash(Dash::Dashed), format!("{b} (simulator)"))
        })
        .collect()
}

/// The controller contact a simulator body belongs to: the same name, one name inside the
/// other, else the contact whose fz it follows (RMS difference under half the contact's RMS
/// force).
fn matching(body: &str, fb: &Series, ctrl: &[(String, Series)]) -> Option<usize> {
    if let Some(k) = ctrl.iter().position(|(c, _)| c == body) {
        return Some(k);
    }
    if let Some(k) = ctrl.iter().position(|(c, _)| c.contains(body) || body.contains(c.as_str())) {
        return Some(k);
    }
    let mut best: Option<(usize, f64)> = None;
    for (k, (_, fc)) in ctrl.iter().enumerate() {
        let both: Vec<(f64, f64)> = fc.iter().zip(fb).filter(|(a, b)| a.1.is_finite() && b.1.is_finite()).map(|(a, b)| (a.1, b.1)).collect();
        if fc.len() != fb.len() || both.len() < 2 || fc.iter().filter(|p| p.1.is_finite()).count() != both.len() {
            continue;
        }
        let rms = |f: &dyn Fn(&(f64, f64)) -> f64| (both.iter().map(|p| f(p).powi(2)).sum::<f64>() / both.len() as f64).sqrt();
        let err = rms(&|p| p.0 - p.1);
        if err < 0.5 * rms(&|p| p.0) && best.is_none_or(|(_, e)| err < e) {
            best = Some((k, err));
        }
    }
    best.map(|b| b.0)
}

/// A dash-dot line at each contact change, one legend entry.
fn contact_changes(events: &[data::Event]) -> Vec<Item> {
    let style = Style::line(grey(0.35), 0.9).dash(Dash::DashDot).alpha(0.8);
    let changes: Vec<&data::Event> = events.iter().filter(|e| e.kind == "contact_added" || e.kind == "contact_removed").collect();
    let named = changes.len() <= 40;
    let mut items: Vec<Item> = Vec::new();
    for e in &changes {
        let label = items.is_empty().then(|| "contact change (+ added, − removed)".to_string());
        items.push(Item { mark: Mark::VLine(e.t), style, label });
        if !named {
            continue;
        }
        let sign = if e.kind.ends_with("added") { "+" } else { "−" };
        items.push(Item::plain(Mark::Text(e.t, f64::NAN, format!("{sign}{}", e.name)), Style::line(grey(0.25), 1.0)));
    }
    items
}
