//! `stepping.svg`: a capture-point step (§4.5.2, the analogue of the thesis's Fig. 4.41). Left,
//! the top view: the real and extended support polygons, the support after the step, the CoM
//! and capture-point traces with the CP at lift-off and touchdown. Right, the CoM's and CP's x
//! over time against the polygons' front edges.
use serde_json::Value;

use super::data::{self, Event};
use super::draw::{grey, Dash, Figure, Item, LegendAt, Mark, Marker, Panel, Style, BLACK_, BLUE, GREEN, ORANGE, RED, SIZE};
use crate::error::Result;
use crate::reader::LogReader;

type Poly = Vec<(f64, f64)>;

/// The step's logged polygons and times (the `phase` events of the stepping supervisor).
#[derive(Default)]
struct Step {
    real: Poly,
    extended: Poly,
    lift: Option<f64>,
    /// The support after the step and the touchdown time.
    land: Option<(Poly, f64)>,
}

fn step(events: &[Event]) -> Option<Step> {
    let mut s: Option<Step> = None;
    let (mut lift, mut land) = (None, None);
    for e in events.iter().filter(|e| e.kind == "phase") {
        let detail = || serde_json::from_str::<Value>(&e.detail).unwrap_or(Value::Null);
        match e.name.as_str() {
            "stepping polygons" => {
                let d = detail();
                s = Some(Step { real: data::points(d.get("real")), extended: data::points(d.get("extended")), ..Default::default() });
            }
            "step lift-off" => lift = Some(e.t),
            "step touchdown" => land = Some((data::points(detail().get("support")), e.t)),
            _ => {}
        }
    }
    s.map(|s| Step { lift, land, ..s })
}

/// The figure, `None` for a run without a capture-point step.
pub fn figure(log: &LogReader) -> Result<Option<Figure>> {
    let Some(step) = step(&data::events(log)?) else { return Ok(None) };
    let st = data::topic(log, crate::topics::STATE)?;
    let (t, com) = data::traces(&st, "com");
    let (tc, cp) = data::traces(&st, "cp");
    if com.is_empty() || cp.is_empty() {
        return Ok(None);
    }
    let panels = vec![top_view(&step, &com, &tc, &cp), forward(&step, &t, &com, &tc, &cp)];
    let size = ((SIZE.0 as f64 * 1.5) as u32, SIZE.1);
    Ok(Some(Figure { title: data::title(log, "capture-point stepping")?, panels, size }))
}

fn top_view(s: &Step, com: &[(f64, f64)], tc: &[f64], cp: &[(f64, f64)]) -> Panel {
    let mut shapes = vec![("real support polygon", &s.real, BLUE, Dash::Solid), ("extended polygon", &s.extended, ORANGE, Dash::Dashed)];
    if let Some((support, _)) = &s.land {
        shapes.push(("support after the step", support, GREEN, Dash::Solid));
    }
    let mut items = Vec::new();
    for (label, p, c, dash) in shapes {
        items.push(Item::plain(Mark::Fill(p.clone()), Style::line(c, 1.0).alpha(0.06)));
        items.push(Item::new(Mark::Line(data::closed(p)), Style::line(c, 1.3).dash(dash), label));
    }
    items.push(Item::new(Mark::Line(com.to_vec()), Style::line(BLACK_, 1.6), "CoM"));
    items.push(Item::new(Mark::Line(cp.to_vec()), Style::line(RED, 1.0), "capture point"));
    for (at, marker, name) in [(s.lift, Marker::Up, "lift-off"), (s.land.as_ref().map(|l| l.1), Marker::Down, "touchdown")] {
        if let Some(at) = at {
            let i = tc.partition_point(|x| *x < at).min(tc.len() - 1);
            items.push(Item::new(Mark::Points(vec![cp[i]], marker), Style::line(RED, 5.0), format!("CP at {name} ({at:.2} s)")));
        }
    }
    Panel { title: Some("top view".into()), x_label: "x [m]".into(), y_label: "y [m]".into(), items, equal_aspect: true, ..Default::default() }
}

fn front(p: &[(f64, f64)]) -> f64 {
    p.iter().map(|q| q.0).fold(f64::NEG_INFINITY, f64::max)
}

fn forward(s: &Step, t: &[f64], com: &[(f64, f64)], tc: &[f64], cp: &[(f64, f64)]) -> Panel {
    let t_end = t[t.len() - 1];
    let t_sw = s.land.as_ref().map_or(t_end, |l| l.1);
    let edge = |a: f64, b: f64, x: f64| Mark::Line(vec![(a, x), (b, x)]);
    let mut items = vec![
        Item::new(edge(0.0, t_sw, front(&s.real)), Style::line(BLUE, 1.2), "real support, front edge"),
        Item::new(edge(0.0, t_sw, front(&s.extended)), Style::line(ORANGE, 1.2).dash(Dash::Dashed), "extended polygon, front edge"),
    ];
    if let Some((support, _)) = &s.land {
        items.push(Item::new(edge(t_sw, t_end, front(support)), Style::line(GREEN, 1.2), "support after the step, front edge"));
    }
    items.push(Item::new(Mark::Line(t.iter().zip(com).map(|(t, p)| (*t, p.0)).collect()), Style::line(BLACK_, 1.6), "CoM x"));
    items.push(Item::new(Mark::Line(tc.iter().zip(cp).map(|(t, p)| (*t, p.0)).collect()), Style::line(RED, 1.0), "capture point x"));
    for (at, name) in [(s.lift, "lift-off"), (s.land.as_ref().map(|l| l.1), "touchdown")] {
        if let Some(at) = at {
            items.push(Item::plain(Mark::VLine(at), Style::line(grey(0.4), 1.0).dash(Dash::Dotted)));
            items.push(Item::plain(Mark::Text(at, f64::NAN, format!("{name} {at:.2} s")), Style::line(BLACK_, 1.0)));
        }
    }
    Panel { title: Some("forward (x) over time".into()), x_label: "t [s]".into(), y_label: "x [m]".into(), items, legend: LegendAt::LowerRight, ..Default::default() }
}
