//! The figure description the figure modules build ([`Figure`], [`Panel`], [`Item`]) and its
//! rendering to SVG with plotters. Text is written as SVG text (no font files are read).
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

use crate::error::{CaptureError, Result};

/// A colour (r, g, b).
pub type Rgb = (u8, u8, u8);

/// Matplotlib's "tab10" cycle, the colours of the Python figures.
pub const TAB10: [Rgb; 10] = [
    (31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
    (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207),
];
/// Black.
pub const BLACK_: Rgb = (0, 0, 0);
/// The tab10 colours by name.
pub const BLUE: Rgb = TAB10[0];
/// Orange (tab10).
pub const ORANGE: Rgb = TAB10[1];
/// Green (tab10).
pub const GREEN: Rgb = TAB10[2];
/// Red (tab10).
pub const RED: Rgb = TAB10[3];
/// Purple (tab10).
pub const PURPLE: Rgb = TAB10[4];
/// A grey of the given lightness (0 black, 1 white), as matplotlib's "0.35".
pub fn grey(l: f64) -> Rgb {
    let v = (l.clamp(0.0, 1.0) * 255.0).round() as u8;
    (v, v, v)
}

/// How a line is stroked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dash {
    /// Solid.
    Solid,
    /// Dashed (`--`).
    Dashed,
    /// Dotted (`:`).
    Dotted,
    /// Dash-dot (`-.`), drawn as short dashes.
    DashDot,
}

/// Stroke of an item: colour, width (px), dash, opacity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// Colour.
    pub color: Rgb,
    /// Line width in pixels (marker size for points).
    pub width: f64,
    /// Dash pattern.
    pub dash: Dash,
    /// Opacity (1 opaque).
    pub alpha: f64,
}

impl Style {
    /// A solid opaque line.
    pub fn line(color: Rgb, width: f64) -> Style {
        Style { color, width, dash: Dash::Solid, alpha: 1.0 }
    }
    /// The same style with a dash pattern.
    pub fn dash(self, dash: Dash) -> Style {
        Style { dash, ..self }
    }
    /// The same style with an opacity.
    pub fn alpha(self, alpha: f64) -> Style {
        Style { alpha, ..self }
    }
}

/// Marker shapes of [`Mark::Points`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Marker {
    /// A filled circle.
    Circle,
    /// A hollow circle (e.g. a start point).
    Ring,
    /// A filled square.
    Square,
    /// A cross (×).
    Cross,
    /// A triangle pointing up.
    Up,
    /// A triangle pointing down.
    Down,
}

/// What an item draws, in data coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum Mark {
    /// A polyline; a non-finite point breaks it.
    Line(Vec<(f64, f64)>),
    /// A filled polygon.
    Fill(Vec<(f64, f64)>),
    /// Markers at points.
    Points(Vec<(f64, f64)>, Marker),
    /// A horizontal line across the axes at y.
    HLine(f64),
    /// A vertical line across the axes at x.
    VLine(f64),
    /// Text at a point (small, left aligned).
    Text(f64, f64, String),
    /// Nothing: a legend entry of its own.
    Legend,
}

/// One drawn thing and its legend entry.
#[derive(Clone, Debug, PartialEq)]
pub struct Item {
    /// What is drawn.
    pub mark: Mark,
    /// How.
    pub style: Style,
    /// Legend entry (`None`: none).
    pub label: Option<String>,
}

impl Item {
    /// A labelled item.
    pub fn new(mark: Mark, style: Style, label: impl Into<String>) -> Item {
        Item { mark, style, label: Some(label.into()) }
    }
    /// An item without a legend entry.
    pub fn plain(mark: Mark, style: Style) -> Item {
        Item { mark, style, label: None }
    }
}

/// Where a panel's legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum LegendAt {
    /// Upper right.
    #[default]
    UpperRight,
    /// Upper left.
    UpperLeft,
    /// Lower right.
    LowerRight,
    /// Beside the axes, on the right (also for any legend of more than 7 entries).
    Outside,
}

/// One set of axes.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Panel {
    /// Title of the axes (the figure's title is [`Figure::title`]).
    pub title: Option<String>,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// What is drawn, in order.
    pub items: Vec<Item>,
    /// Equal scale on both axes (top views): the shorter range is widened.
    pub equal_aspect: bool,
    /// Logarithmic y axis (values ≤ 0 are left out).
    pub log_y: bool,
    /// Fixed x range (default: the data's).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (default: the data's).
    pub y_range: Option<(f64, f64)>,
    /// Legend position.
    pub legend: LegendAt,
}

/// A figure: a title over panels side by side.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// The figure's title.
    pub title: String,
    /// The panels, left to right.
    pub panels: Vec<Panel>,
    /// Size in pixels.
    pub size: (u32, u32),
}

/// The default figure size (matplotlib's 10 × 5 in at 100 dpi).
pub const SIZE: (u32, u32) = (1000, 500);

impl Figure {
    /// A figure of one panel.
    pub fn single(title: String, panel: Panel) -> Figure {
        Figure { title, panels: vec![panel], size: SIZE }
    }

    /// Writes the figure as an SVG file.
    pub fn write_svg(&self, path: &Path) -> Result<()> {
        let mut svg = String::new();
        self.draw(SVGBackend::with_string(&mut svg, self.size).into_drawing_area())
            .map_err(|e| CaptureError::InvalidInput(format!("{}: drawing failed: {e}", path.display())))?;
        std::fs::write(path, svg).map_err(|e| CaptureError::io(path, e))
    }

    fn draw(&self, root: DrawingArea<SVGBackend<'_>, Shift>) -> R<()> {
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(&self.title, ("sans-serif", 18)).map_err(err)?;
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(&areas) {
            draw_panel(panel, area)?;
        }
        root.present().map_err(err)?;
        Ok(())
    }
}

fn color(s: &Style) -> RGBAColor {
    RGBColor(s.color.0, s.color.1, s.color.2).mix(s.alpha)
}

fn stroke(s: &Style) -> ShapeStyle {
    color(s).stroke_width(s.width.round().max(1.0) as u32)
}

/// The data range of a panel: the items' finite points (lines at a coordinate count on their
/// axis), widened by 5 %, or the fixed range.
fn ranges(p: &Panel, wide: f64) -> ((f64, f64), (f64, f64)) {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for it in &p.items {
        match &it.mark {
            Mark::Line(v) | Mark::Fill(v) | Mark::Points(v, _) => {
                for &(x, y) in v {
                    if x.is_finite() && y.is_finite() {
                        xs.push(x);
                        ys.push(y);
                    }
                }
            }
            Mark::HLine(y) => ys.push(*y),
            Mark::VLine(x) => xs.push(*x),
            Mark::Text(..) | Mark::Legend => {}
        }
    }
    let ys: Vec<f64> = ys.into_iter().filter_map(|y| y_of(p, y)).collect();
    let x = p.x_range.unwrap_or_else(|| padded(&xs));
    let y = p.y_range.map(|(a, b)| (y_of(p, a).unwrap_or(a), y_of(p, b).unwrap_or(b))).unwrap_or_else(|| padded(&ys));
    if p.equal_aspect { equal(x, y, wide) } else { (x, y) }
}

/// y in axis coordinates: log10 on a log axis (`None` for y ≤ 0 there).
fn y_of(p: &Panel, y: f64) -> Option<f64> {
    if !p.log_y {
        return Some(y);
    }
    (y > 0.0).then(|| y.log10())
}

fn padded(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
    (lo - pad, hi + pad)
}

/// Widens the shorter range so that a unit is as long on both axes, for a plot area `wide`
/// times wider than high.
fn equal(x: (f64, f64), y: (f64, f64), wide: f64) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (x.1 - x.0, y.1 - y.0);
    if w > wide * h {
        let c = 0.5 * (y.0 + y.1);
        (x, (c - w / wide / 2.0, c + w / wide / 2.0))
    } else {
        let c = 0.5 * (x.0 + x.1);
        ((c - h * wide / 2.0, c + h * wide / 2.0), y)
    }
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// Legends of more entries than this go beside the axes (as matplotlib's figures did).
const INSIDE_LEGEND_MAX: usize = 7;

/// The panel's phases: room for a legend beside the axes, the axes and their grid, the items,
/// the legend.
fn draw_panel<'b>(p: &Panel, area: &DrawingArea<SVGBackend<'b>, Shift>) -> R<()> {
    let labels: Vec<&Item> = p.items.iter().filter(|i| i.label.is_some()).collect();
    let outside = p.legend == LegendAt::Outside || labels.len() > INSIDE_LEGEND_MAX;
    let (w, _) = area.dim_in_pixel();
    let side_w = if outside { legend_width(&labels).min(w as i32 * 2 / 5) } else { 0 };
    let (plot, side) = area.split_horizontally(w as i32 - side_w);
    let mut chart = axes(p, &plot)?;
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let ((x0, x1), (y0, y1)) = ((xr.start, xr.end), (yr.start, yr.end));
    for it in &p.items {
        draw_item(&mut chart, p, it, (x0, x1), (y0, y1))?;
    }
    if outside {
        return side_legend(&labels, &side);
    }
    if !labels.is_empty() {
        let pos = match p.legend {
            LegendAt::UpperLeft => SeriesLabelPosition::UpperLeft,
            LegendAt::LowerRight => SeriesLabelPosition::LowerRight,
            LegendAt::UpperRight | LegendAt::Outside => SeriesLabelPosition::UpperRight,
        };
        chart.configure_series_labels().position(pos).background_style(WHITE.mix(0.85)).border_style(BLACK.mix(0.3)).label_font(("sans-serif", 11)).draw().map_err(err)?;
    }
    Ok(())
}

/// The axes over the panel's data ranges, with grid, tick labels and axis labels.
fn axes<'a, 'b>(p: &Panel, area: &'a DrawingArea<SVGBackend<'b>, Shift>) -> R<Chart<'a, 'b>> {
    let (w, h) = area.dim_in_pixel();
    let caption = if p.title.is_some() { 25.0 } else { 0.0 };
    let wide = (w as f64 - 90.0).max(1.0) / (h as f64 - 60.0 - caption).max(1.0);
    let ((x0, x1), (y0, y1)) = ranges(p, wide);
    let mut b = ChartBuilder::on(area);
    b.margin(10).x_label_area_size(40).y_label_area_size(70);
    if let Some(t) = &p.title {
        b.caption(t, ("sans-serif", 14));
    }
    let mut chart = b.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
    let log_y = p.log_y;
    let fmt = move |y: &f64| if log_y { format!("{}", two_digits(10f64.powf(*y))) } else { format!("{y}") };
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .y_label_formatter(&|y| short(&fmt(y)))
        .x_label_formatter(&|x| short(&format!("{x}")))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.12))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// Width (px) of a legend beside the axes: the longest label at about 6 px a character.
fn legend_width(labels: &[&Item]) -> i32 {
    let longest = labels.iter().filter_map(|i| i.label.as_ref()).map(|l| l.chars().count()).max().unwrap_or(0);
    40 + 6 * longest as i32
}

/// The legend beside the axes: a line sample and the label per entry, from the top.
fn side_legend(labels: &[&Item], area: &DrawingArea<SVGBackend<'_>, Shift>) -> R<()> {
    for (k, it) in labels.iter().enumerate() {
        let y = 50 + 16 * k as i32;
        if !matches!(it.mark, Mark::Legend) {
            area.draw(&PathElement::new(vec![(4, y), (24, y)], stroke(&it.style))).map_err(err)?;
        }
        let text = it.label.as_deref().unwrap_or_default();
        area.draw(&Text::new(text.to_string(), (30, y - 6), ("sans-serif", 11).into_font())).map_err(err)?;
    }
    Ok(())
}

/// `v` rounded to two significant digits (the labels of a log axis).
fn two_digits(v: f64) -> f64 {
    if v <= 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powf(v.log10().floor() - 1.0);
    (v / scale).round() * scale
}

/// A tick label of at most 4 significant digits (plotters prints every digit of the float).
fn short(s: &str) -> String {
    match s.parse::<f64>() {
        Ok(v) if v.abs() < 1e-12 => "0".into(),
        Ok(v) => {
            let r = format!("{:.4}", v).trim_end_matches('0').trim_end_matches('.').to_string();
            if v.abs() >= 1e5 || v.abs() < 1e-3 { format!("{v:.2e}") } else { r }
        }
        Err(_) => s.to_string(),
    }
}

fn draw_item<'a, 'b>(chart: &mut Chart<'a, 'b>, p: &Panel, it: &Item, x: (f64, f64), y: (f64, f64)) -> R<()> {
    let s = it.style;
    let map = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> { pts.iter().map(|&(a, b)| (a, y_of(p, b).unwrap_or(f64::NAN))).collect() };
    let anno = match &it.mark {
        Mark::Line(v) => lines(chart, &map(v), s)?,
        Mark::HLine(v) => lines(chart, &map(&[(x.0, *v), (x.1, *v)]), s)?,
        Mark::VLine(v) => lines(chart, &[(*v, y.0), (*v, y.1)], s)?,
        Mark::Fill(v) => chart.draw_series(std::iter::once(Polygon::new(map(v), color(&s).filled()))).map_err(err)?,
        Mark::Points(v, m) => points(chart, &map(v), *m, s)?,
        Mark::Text(a, b, t) => {
            let ax = if a.is_finite() { *a } else { x.0 + 0.005 * (x.1 - x.0) };
            let ay = if b.is_finite() { y_of(p, *b).unwrap_or(y.0) } else { y.1 - 0.03 * (y.1 - y.0) };
            let at = (ax, ay);
            chart.draw_series(std::iter::once(Text::new(t.clone(), at, ("sans-serif", 11).into_font().color(&color(&s))))).map_err(err)?
        }
        Mark::Legend => chart.draw_series(std::iter::empty::<PathElement<(f64, f64)>>()).map_err(err)?,
    };
    if let Some(label) = &it.label {
        let st = stroke(&s);
        anno.label(label.as_str()).legend(move |(lx, ly)| PathElement::new(vec![(lx, ly), (lx + 18, ly)], st));
    }
    Ok(())
}

type Anno<'a, 'b> = plotters::chart::SeriesAnno<'a, SVGBackend<'b>>;
type R<T> = std::result::Result<T, String>;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// A polyline broken at non-finite points, solid or dashed.
fn lines<'a, 'c, 'b>(chart: &'c mut Chart<'a, 'b>, pts: &[(f64, f64)], s: Style) -> R<&'c mut Anno<'a, 'b>> {
    let runs: Vec<Vec<(f64, f64)>> = pts
        .split(|(a, b)| !a.is_finite() || !b.is_finite())
        .filter(|r| !r.is_empty())
        .map(<[(f64, f64)]>::to_vec)
        .collect();
    let st = stroke(&s);
    let pattern = match s.dash {
        Dash::Solid => return chart.draw_series(runs.into_iter().map(|r| PathElement::new(r, st))).map_err(err),
        Dash::Dashed => (8.0, 5.0),
        Dash::Dotted => (2.0, 4.0),
        Dash::DashDot => (6.0, 3.0),
    };
    let px = |p: &(f64, f64)| {
        let (x, y) = chart.backend_coord(p);
        (x as f64, y as f64)
    };
    let pieces: Vec<Vec<(f64, f64)>> = runs.iter().flat_map(|r| dashes(r, &r.iter().map(px).collect::<Vec<_>>(), pattern)).collect();
    chart.draw_series(pieces.into_iter().map(|r| PathElement::new(r, st))).map_err(err)
}

/// The "on" pieces of a dashed polyline: `pts` in data coordinates, `px` the same points in
/// pixels, `(on, off)` the pattern's lengths in pixels, carried over from segment to segment
/// (so that a densely sampled line is dashed too).
fn dashes(pts: &[(f64, f64)], px: &[(f64, f64)], (on, off): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let (mut drawing, mut left) = (true, on);
    let mut piece = vec![pts[0]];
    for i in 1..pts.len() {
        let (a, b) = (pts[i - 1], pts[i]);
        let len = (px[i].0 - px[i - 1].0).hypot(px[i].1 - px[i - 1].1);
        let mut done = 0.0;
        while len - done > left {
            done += left;
            let f = done / len;
            let cut = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            if drawing {
                piece.push(cut);
                out.push(std::mem::take(&mut piece));
            } else {
                piece = vec![cut];
            }
            drawing = !drawing;
            left = if drawing { on } else { off };
        }
        left -= len - done;
        if drawing {
            piece.push(b);
        }
    }
    if drawing && piece.len() > 1 {
        out.push(piece);
    }
    out
}

fn points<'a, 'c, 'b>(chart: &'c mut Chart<'a, 'b>, pts: &[(f64, f64)], m: Marker, s: Style) -> R<&'c mut Anno<'a, 'b>> {
    let c = color(&s);
    let r = s.width.round().max(2.0) as i32;
    let pts: Vec<(f64, f64)> = pts.iter().copied().filter(|(a, b)| a.is_finite() && b.is_finite()).collect();
    let it = pts.into_iter();
    match m {
        Marker::Circle => chart.draw_series(it.map(|p| Circle::new(p, r, c.filled()))),
        Marker::Ring => chart.draw_series(it.map(|p| Circle::new(p, r, BLACK.stroke_width(1)))),
        Marker::Square => chart.draw_series(it.map(|p| EmptyElement::at(p) + Rectangle::new([(-r, -r), (r, r)], c.filled()))),
        Marker::Cross => chart.draw_series(it.map(|p| Cross::new(p, r, c.stroke_width(2)))),
        Marker::Up => chart.draw_series(it.map(|p| TriangleMarker::new(p, r, c.filled()))),
        Marker::Down => chart.draw_series(it.map(|p| EmptyElement::at(p) + Polygon::new(vec![(-r, -r), (r, -r), (0, r)], c.filled()))),
    }
    .map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_labels_round_to_two_digits() {
        assert_eq!(two_digits(3162.2777), 3200.0);
        assert_eq!(two_digits(31.6228), 32.0);
        assert_eq!(short("0.000000000000000027"), "0");
        assert_eq!(short("0.15000000000000002"), "0.15");
    }

    #[test]
    fn dashes_carry_over_dense_samples() {
        // 100 samples 1 px apart: dashes of 8 px with gaps of 5 px, about 100 / 13 of them.
        let pts: Vec<(f64, f64)> = (0..100).map(|i| (i as f64, 0.0)).collect();
        let d = dashes(&pts, &pts, (8.0, 5.0));
        assert_eq!(d.len(), 8);
        assert!(d.iter().all(|p| p.len() >= 2));
        assert!(((d[0].last().unwrap().0 - d[0][0].0) - 8.0).abs() < 1e-9);
        assert!((d[1][0].0 - 13.0).abs() < 1e-9);
    }

    #[test]
    fn equal_aspect_widens_the_short_axis() {
        let (x, y) = equal((0.0, 1.0), (0.0, 1.0), 2.0);
        assert_eq!(y, (0.0, 1.0));
        assert!(((x.1 - x.0) - 2.0).abs() < 1e-12 && ((x.0 + x.1) / 2.0 - 0.5).abs() < 1e-12);
    }

    #[test]
    fn an_svg_has_the_title_and_the_lines() {
        let panel = Panel { x_label: "t [s]".into(), y_label: "y".into(), items: vec![Item::new(Mark::Line(vec![(0.0, 1.0), (f64::NAN, 0.0), (1.0, 2.0), (2.0, 3.0)]), Style::line(BLUE, 1.0), "series a")], ..Default::default() };
        let path = std::env::temp_dir().join(format!("osid-figure-{}.svg", std::process::id()));
        Figure::single("robot · scene — what".into(), panel).write_svg(&path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).ok();
        assert!(svg.contains("robot · scene — what") && svg.contains("series a") && svg.contains("<polyline"));
    }
}
