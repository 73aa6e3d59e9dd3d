//! Line charts of evolution, like the paper's Figure 6 (fitness per generation),
//! drawn by plotters as PNG and as SVG from one description, labelled in the
//! snapshots' embedded font.

use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use tiny_skia::{IntSize, Pixmap};

use super::snapshot::{MAX_PIXELS, RenderError};
use super::text::FONT_BYTES;

/// One line of a chart.
#[derive(Clone, Debug)]
pub struct Curve {
    /// Shown in the legend; an empty label is left out of it.
    pub label: String,
    /// (x, y) points, in order of x.
    pub points: Vec<(f64, f64)>,
    /// RGB colour.
    pub colour: [u8; 3],
    /// Line width in pixels at 1x.
    pub width: f32,
    /// Dashed rather than solid.
    pub dashed: bool,
}

/// A shaded band between two curves over the same x (a spread).
#[derive(Clone, Debug)]
pub struct Band {
    /// (x, low, high) points, in order of x.
    pub points: Vec<(f64, f64, f64)>,
    /// RGB colour, drawn translucent.
    pub colour: [u8; 3],
}

/// A line chart.
#[derive(Clone, Debug, Default)]
pub struct Chart {
    /// The title line.
    pub title: String,
    /// The x axis's label.
    pub x_label: String,
    /// The y axis's label.
    pub y_label: String,
    /// Lines, drawn in order over the bands.
    pub curves: Vec<Curve>,
    /// Shaded bands, drawn first.
    pub bands: Vec<Band>,
    /// Horizontal reference lines with their labels.
    pub guides: Vec<(f64, String)>,
}

/// Room round the plot for the title, the axes' labels, and the legend and guide labels
/// on the right, pixels.
const MARGIN: (u32, u32, u32, u32) = (20, 270, 20, 20);
const INK: RGBColor = RGBColor(40, 40, 40);
const GRID: RGBColor = RGBColor(225, 225, 225);
const GUIDE: RGBColor = RGBColor(120, 120, 120);
const FONT: &str = "sans-serif";

/// The data ranges the chart shows: every finite point, from 0 up (fitness starts at 0
/// in the paper's figure), with a little headroom above.
fn ranges(chart: &Chart) -> ((f64, f64), (f64, f64)) {
    let xs = chart
        .curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.0));
    let ys = chart
        .curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .chain(
            chart
                .bands
                .iter()
                .flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2])),
        )
        .chain(chart.guides.iter().map(|g| g.0));
    let range = |v: &mut dyn Iterator<Item = f64>| {
        v.filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    };
    let (mut x, mut y) = (range(&mut xs.into_iter()), range(&mut ys.into_iter()));
    if x.0 > x.1 {
        x = (0.0, 1.0);
    }
    if y.0 > y.1 {
        y = (0.0, 1.0);
    }
    if x.1 - x.0 < 1e-9 {
        x.1 = x.0 + 1.0;
    }
    (x, (y.0.min(0.0), y.1 + 0.1 * (y.1 - y.0).max(10.0)))
}

fn colour(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Draws `chart` on `root`, whatever the backend.
fn draw<DB: DrawingBackend>(chart: &Chart, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        // The bytes are our own embedded font, which text.rs's tests parse.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (x, y) = ranges(chart);
    let (l, r, t, b) = MARGIN;
    let mut ctx = ChartBuilder::on(root)
        .margin_left(l)
        .margin_right(r)
        .margin_top(t)
        .margin_bottom(b)
        .caption(&chart.title, (FONT, 30).into_font().color(&INK))
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(err)?;
    let label = (FONT, 18).into_font().color(&INK);
    let beside = label.pos(Pos::new(HPos::Left, VPos::Center));
    let integer_x = x.1 - x.0 >= 5.0;
    ctx.configure_mesh()
        .disable_x_mesh()
        .y_max_light_lines(0)
        .bold_line_style(GRID)
        .axis_style(INK.stroke_width(2))
        .x_labels(11)
        .y_labels(9)
        .x_label_formatter(&|v| {
            if integer_x {
                format!("{}", v.round())
            } else {
                format!("{v:.2}")
            }
        })
        .y_label_formatter(&|v| format!("{}", (v * 100.0).round() / 100.0))
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(label.clone())
        .axis_desc_style(label.clone())
        .draw()
        .map_err(err)?;
    for band in &chart.bands {
        let upper = band.points.iter().map(|p| (p.0, p.2));
        let lower = band.points.iter().rev().map(|p| (p.0, p.1));
        let shade = colour(band.colour).mix(0.25).filled();
        ctx.draw_series([Polygon::new(upper.chain(lower).collect::<Vec<_>>(), shade)])
            .map_err(err)?;
    }
    let right = ctx.backend_coord(&(x.1, y.0)).0 + 8;
    for (gy, text) in &chart.guides {
        ctx.draw_series(DashedLineSeries::new(
            [(x.0, *gy), (x.1, *gy)],
            8,
            6,
            GUIDE.stroke_width(1),
        ))
        .map_err(err)?;
        let at = (right, ctx.backend_coord(&(x.1, *gy)).1);
        root.draw(&Text::new(text.as_str(), at, beside.color(&GUIDE)))
            .map_err(err)?;
    }
    for c in &chart.curves {
        let style = colour(c.colour).stroke_width(c.width.round().max(1.0) as u32);
        let points = c
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        if c.dashed {
            ctx.draw_series(DashedLineSeries::new(points, 10, 6, style))
                .map_err(err)?;
        } else {
            ctx.draw_series(LineSeries::new(points, style))
                .map_err(err)?;
        }
    }
    let top = ctx.backend_coord(&(x.0, y.1)).1;
    for (i, c) in chart
        .curves
        .iter()
        .filter(|c| !c.label.is_empty())
        .enumerate()
    {
        let ly = top + 60 + 24 * i as i32;
        let swatch = [(right, ly - 2), (right + 22, ly + 2)];
        root.draw(&Rectangle::new(swatch, colour(c.colour).filled()))
            .map_err(err)?;
        root.draw(&Text::new(
            c.label.as_str(),
            (right + 28, ly),
            beside.clone(),
        ))
        .map_err(err)?;
    }
    root.present().map_err(err)
}

fn check_size(w: u32, h: u32) -> Result<(), RenderError> {
    if w < 400 || h < 250 || u64::from(w) * u64::from(h) > MAX_PIXELS {
        return Err(RenderError::Size(w, h));
    }
    Ok(())
}

/// The chart as a PNG image of `w` x `h` pixels.
pub fn chart_png(chart: &Chart, w: u32, h: u32) -> Result<Vec<u8>, RenderError> {
    check_size(w, h)?;
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    draw(
        chart,
        &BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(),
    )
    .map_err(RenderError::Draw)?;
    let rgba = rgb
        .chunks(3)
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    let size = IntSize::from_wh(w, h).ok_or(RenderError::Size(w, h))?;
    let pm = Pixmap::from_vec(rgba, size).ok_or(RenderError::Size(w, h))?;
    pm.encode_png()
        .map_err(|e| RenderError::Encode(e.to_string()))
}

/// The chart as an SVG document of `w` x `h` units.
pub fn chart_svg(chart: &Chart, w: u32, h: u32) -> Result<String, RenderError> {
    check_size(w, h)?;
    let mut svg = String::new();
    draw(
        chart,
        &SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area(),
    )
    .map_err(RenderError::Draw)?;
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> Chart {
        Chart {
            title: "fitness".into(),
            x_label: "generation".into(),
            y_label: "fitness".into(),
            curves: vec![Curve {
                label: "best".into(),
                points: vec![(0.0, 60.0), (1.0, 80.0), (2.0, 120.0)],
                colour: [0, 114, 178],
                width: 3.0,
                dashed: false,
            }],
            bands: vec![Band {
                points: vec![(0.0, 50.0, 70.0), (2.0, 90.0, 130.0)],
                colour: [0, 114, 178],
            }],
            guides: vec![(60.0, "first low wall".into())],
        }
    }

    #[test]
    fn a_chart_renders_as_png_and_svg_and_the_curve_is_drawn() {
        let png = chart_png(&chart(), 800, 500).unwrap();
        let pm = Pixmap::decode_png(&png).unwrap();
        assert_eq!((pm.width(), pm.height()), (800, 500));
        let blue = pm
            .pixels()
            .iter()
            .filter(|c| c.blue() > 150 && c.red() < 60)
            .count();
        assert!(
            blue > 300,
            "the curve is drawn: {blue} pixels of its colour"
        );
        let svg = chart_svg(&chart(), 800, 500).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("<polyline") && svg.contains("first low wall")
        );
    }

    #[test]
    fn empty_or_degenerate_charts_do_not_panic() {
        let empty = Chart::default();
        assert!(chart_png(&empty, 800, 500).is_ok());
        assert!(chart_svg(&empty, 800, 500).is_ok());
        assert!(chart_png(&chart(), 10, 10).is_err());
        let mut nan = chart();
        nan.curves[0].points.push((f64::NAN, f64::INFINITY));
        nan.bands[0]
            .points
            .push((f64::NAN, 1e300, f64::NEG_INFINITY));
        nan.guides.push((f64::NAN, "nowhere".into()));
        assert!(chart_png(&nan, 800, 500).is_ok());
        assert!(chart_svg(&nan, 800, 500).is_ok());
    }
}
