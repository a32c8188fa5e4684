//! `timing.svg`: the controller's compute time per tick (total, solve, formulation, rbd)
//! against the thesis's 4.5 ms control period (Fig. 4.6); a log axis when the times span more
//! than a factor of 30.
use super::data;
use super::draw::{Dash, Figure, Item, LegendAt, Mark, Panel, Style, BLACK_, BLUE, ORANGE, PURPLE, RED};
use crate::error::Result;
use crate::reader::LogReader;

/// The thesis's control period budget (µs).
const BUDGET_US: f64 = 4500.0;
/// The data in the lower 72 % of the axes, the legend above.
const ROOM: f64 = 0.72;

fn us(x: f64) -> String {
    if x >= 1000.0 { format!("{:.2} ms", x / 1000.0) } else { format!("{x:.0} µs") }
}

/// The figure, `None` without timings.
pub fn figure(log: &LogReader) -> Result<Option<Figure>> {
    let msgs = data::topic(log, crate::topics::CONTROLLER)?;
    let total = data::present(&msgs, &["timings", "total_us"]);
    if total.is_empty() {
        return Ok(None);
    }
    let mut items = Vec::new();
    let mut all: Vec<f64> = total.iter().map(|p| p.1).collect();
    for (name, c) in [("solve", BLUE), ("formulation", ORANGE), ("rbd", PURPLE)] {
        let s = data::present(&msgs, &["timings", &format!("{name}_us")]);
        if !s.is_empty() {
            let v: Vec<f64> = s.iter().map(|p| p.1).collect();
            items.push(Item::new(Mark::Line(s), Style::line(c, 0.8).alpha(0.85), format!("{name} (median {})", us(data::median(&v)))));
            all.extend(v);
        }
    }
    let tv: Vec<f64> = total.iter().map(|p| p.1).collect();
    let (med, max) = (data::median(&tv), tv.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    let n = total.len();
    items.push(Item::new(Mark::Line(total), Style::line(BLACK_, 1.0), format!("total (median {}, max {})", us(med), us(max))));
    let pos: Vec<f64> = all.into_iter().filter(|v| v.is_finite() && *v > 0.0).collect();
    let (lo, hi) = pos.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let log_y = !pos.is_empty() && hi / lo.max(1e-3) > 30.0;
    let ymax = if pos.is_empty() { max } else { hi };
    let top = budget(&mut items, log_y, ymax, max);
    let y_range = if log_y {
        let lo = lo / 1.3;
        Some((lo, 10f64.powf(lo.log10() + ((top * 1.15).log10() - lo.log10()) / ROOM)))
    } else {
        Some((0.0, top * 1.05 / ROOM))
    };
    let panel = Panel { x_label: "time [s]".into(), y_label: "compute time per tick [µs]".into(), items, log_y, y_range, legend: LegendAt::UpperLeft, ..Default::default() };
    Ok(Some(Figure::single(data::title(log, &format!("controller compute time ({n} ticks)"))?, panel)))
}

/// The budget line when it is near the data (else a legend entry saying how far); returns
/// the top of the data and the line.
fn budget(items: &mut Vec<Item>, log_y: bool, ymax: f64, max: f64) -> f64 {
    let style = Style::line(RED, 1.2).dash(Dash::Dashed);
    if BUDGET_US <= if log_y { 20.0 } else { 1.5 } * ymax {
        items.push(Item::new(Mark::HLine(BUDGET_US), style, "4.5 ms budget (thesis)"));
        ymax.max(BUDGET_US)
    } else {
        items.push(Item::new(Mark::Legend, Style::line((255, 255, 255), 1.0), format!("4.5 ms budget (thesis) above the axis: max total = {:.1}% of it", 100.0 * max / BUDGET_US)));
        ymax
    }
}
