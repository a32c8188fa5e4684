//! `walking.svg`: top view of a walk — the footprints the feet stood on, the CoM and the ZMP,
//! planned by the pattern generator (dashed) and measured — and `swing.svg`: the height of the
//! swinging sole against its planned profile (thesis Fig. 4.34).
use serde_json::Value;

use super::data;
use super::draw::{grey, Dash, Figure, Item, Mark, Panel, Style, BLACK_, BLUE, GREEN};
use crate::error::Result;
use crate::reader::LogReader;

/// A gap between swing samples longer than this starts a new step (s).
const STEP_GAP: f64 = 0.0015;
const NAVY: (u8, u8, u8) = (0, 0, 128);

/// The walking top view, `None` without `/walking`.
pub fn footprints(log: &LogReader) -> Result<Option<Figure>> {
    let walk = data::topic(log, crate::topics::WALKING)?;
    if walk.is_empty() {
        return Ok(None);
    }
    let mut items = Vec::new();
    for (k, p) in prints(&walk).into_iter().enumerate() {
        items.push(Item::plain(Mark::Fill(p.clone()), Style::line(grey(0.6), 1.0).alpha(0.15)));
        items.push(Item { mark: Mark::Line(p), style: Style::line(grey(0.35), 0.9), label: (k == 0).then(|| "footprints".into()) });
    }
    let st = data::topic(log, crate::topics::STATE)?;
    let (_, zmp) = data::traces(&st, "zmp");
    let (_, com) = data::traces(&st, "com");
    let planned = |key: &str| walk.iter().filter_map(|(_, m)| data::xy(m.get(key))).collect::<Vec<_>>();
    if !zmp.is_empty() {
        items.push(Item::new(Mark::Line(zmp), Style::line(BLUE, 0.6).alpha(0.6), "ZMP (simulator)"));
    }
    items.push(Item::new(Mark::Line(planned("zmp_ref")), Style::line(NAVY, 1.0).dash(Dash::Dashed), "ZMP (planned)"));
    if !com.is_empty() {
        items.push(Item::new(Mark::Line(com), Style::line(BLACK_, 1.6), "CoM (measured)"));
    }
    items.push(Item::new(Mark::Line(planned("com_ref")), Style::line(GREEN, 1.2).dash(Dash::Dashed), "CoM (planned)"));
    let panel = Panel { x_label: "x [m]".into(), y_label: "y [m]".into(), items, equal_aspect: true, ..Default::default() };
    Ok(Some(Figure::single(data::title(log, "walking: footprints, CoM and ZMP")?, panel)))
}

/// The distinct footprints the feet stood on (the first two footsteps of each tick), as closed
/// rectangles of the foot size.
fn prints(walk: &[(f64, Value)]) -> Vec<Vec<(f64, f64)>> {
    let mut seen: Vec<(i64, i64, i64)> = Vec::new();
    let mut out = Vec::new();
    for (_, m) in walk {
        let (l, w) = data::xy(m.get("foot_size")).unwrap_or((0.0, 0.0));
        let steps = m.get("footsteps").and_then(Value::as_array).cloned().unwrap_or_default();
        for s in steps.iter().take(2) {
            let (x, y, yaw) = (data::num(s.get(1)), data::num(s.get(2)), data::num(s.get(3)));
            let key = ((x * 1e3).round() as i64, (y * 1e3).round() as i64, (yaw * 1e2).round() as i64);
            if seen.contains(&key) {
                continue;
            }
            seen.push(key);
            let (c, sn) = (yaw.cos(), yaw.sin());
            let corner = |a: f64, b: f64| (x + c * a - sn * b, y + sn * a + c * b);
            out.push(vec![corner(l / 2.0, w / 2.0), corner(-l / 2.0, w / 2.0), corner(-l / 2.0, -w / 2.0), corner(l / 2.0, -w / 2.0), corner(l / 2.0, w / 2.0)]);
        }
    }
    out
}

/// The swing-foot heights, `None` when no tick has a swinging foot.
pub fn swing(log: &LogReader) -> Result<Option<Figure>> {
    let walk: Vec<(f64, Value)> = data::topic(log, crate::topics::WALKING)?.into_iter().filter(|(_, m)| m.get("swing").is_some_and(|v| !v.is_null())).collect();
    if walk.is_empty() {
        return Ok(None);
    }
    let height = |key: &str| -> Vec<(f64, f64)> {
        let mut prev = f64::NEG_INFINITY;
        let mut out = Vec::new();
        for (t, m) in &walk {
            if t - prev > STEP_GAP && prev.is_finite() {
                out.push((*t, f64::NAN)); // a new step: break the line
            }
            out.push((*t, data::num(m.get(key).and_then(|v| v.get(2)))));
            prev = *t;
        }
        out
    };
    let items = vec![
        Item::new(Mark::Line(height("swing_ref")), Style::line(GREEN, 1.2).dash(Dash::Dashed), "planned"),
        Item::new(Mark::Line(height("swing")), Style::line(BLACK_, 1.2), "measured"),
    ];
    let panel = Panel { x_label: "t [s]".into(), y_label: "swing sole height [m]".into(), items, ..Default::default() };
    Ok(Some(Figure::single(data::title(log, "walking: swing feet")?, panel)))
}
