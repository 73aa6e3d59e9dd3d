//! Line charts of evolution, like the paper's Figure 6 (fitness per generation),
//! drawn as PNG with the snapshots' primitives and font, and as SVG.

use std::fmt::Write;

use tiny_skia::Pixmap;

use super::snapshot::{
    Pen, RenderError, fill_box, fill_path, fmt_tick, line_path, nice_step, polygon_path, stroke,
    ticks,
};
use super::text::{draw_text, text_width};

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

const MARGIN_L: f32 = 80.0;
const MARGIN_R: f32 = 270.0;
const MARGIN_T: f32 = 90.0;
const MARGIN_B: f32 = 60.0;
const INK: [u8; 3] = [40, 40, 40];
const GRID: [u8; 3] = [225, 225, 225];

/// The chart's data ranges and its mapping to pixels.
struct Frame {
    x: (f64, f64),
    y: (f64, f64),
    w: f32,
    h: f32,
}

impl Frame {
    fn new(chart: &Chart, w: u32, h: u32) -> Result<Self, RenderError> {
        if w < 400 || h < 250 {
            return Err(RenderError::Size(w, h));
        }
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
        // Fitness starts at 0 in the paper's figure; a little headroom above.
        y = (y.0.min(0.0), y.1 + 0.1 * (y.1 - y.0).max(10.0));
        Ok(Self {
            x,
            y,
            w: w as f32,
            h: h as f32,
        })
    }

    fn px(&self, x: f64) -> f32 {
        MARGIN_L + ((x - self.x.0) / (self.x.1 - self.x.0)) as f32 * (self.w - MARGIN_L - MARGIN_R)
    }

    fn py(&self, y: f64) -> f32 {
        self.h
            - MARGIN_B
            - ((y - self.y.0) / (self.y.1 - self.y.0)) as f32 * (self.h - MARGIN_T - MARGIN_B)
    }

    fn x_ticks(&self) -> (Vec<f32>, f32) {
        let step = nice_step((self.x.1 - self.x.0) as f32 / 10.0).max(1.0);
        (ticks(self.x.0 as f32, self.x.1 as f32, step), step)
    }

    fn y_ticks(&self) -> (Vec<f32>, f32) {
        let step = nice_step((self.y.1 - self.y.0) as f32 / 8.0);
        (ticks(self.y.0 as f32, self.y.1 as f32, step), step)
    }
}

/// The chart as a PNG image of `w` x `h` pixels.
pub fn chart_png(chart: &Chart, w: u32, h: u32) -> Result<Vec<u8>, RenderError> {
    let f = Frame::new(chart, w, h)?;
    let mut pm = Pixmap::new(w, h).ok_or(RenderError::Size(w, h))?;
    pm.fill(tiny_skia::Color::WHITE);
    let (left, right, top, bottom) = (MARGIN_L, f.w - MARGIN_R, MARGIN_T, f.h - MARGIN_B);
    let (yt, ystep) = f.y_ticks();
    for v in &yt {
        let y = f.py(*v as f64);
        stroke(
            &mut pm,
            line_path((left, y), (right, y)),
            &Pen::new(GRID, 1.0),
            None,
        );
        let label = fmt_tick(*v, ystep);
        draw_text(
            &mut pm,
            &label,
            left - 8.0 - text_width(&label, 2),
            y - 7.0,
            2,
            INK,
        );
    }
    let (xt, xstep) = f.x_ticks();
    for v in &xt {
        let x = f.px(*v as f64);
        stroke(
            &mut pm,
            line_path((x, bottom), (x, bottom + 6.0)),
            &Pen::new(INK, 1.5),
            None,
        );
        let label = fmt_tick(*v, xstep);
        draw_text(
            &mut pm,
            &label,
            x - text_width(&label, 2) / 2.0,
            bottom + 12.0,
            2,
            INK,
        );
    }
    for band in &chart.bands {
        let upper = band.points.iter().map(|p| (f.px(p.0), f.py(p.2)));
        let lower = band.points.iter().rev().map(|p| (f.px(p.0), f.py(p.1)));
        let outline: Vec<(f32, f32)> = upper.chain(lower).collect();
        fill_path(&mut pm, polygon_path(&outline), band.colour, 60, None);
    }
    for (y, label) in &chart.guides {
        let py = f.py(*y);
        let pen = Pen {
            dash: Some((8.0, 6.0)),
            ..Pen::new([120, 120, 120], 1.5)
        };
        stroke(&mut pm, line_path((left, py), (right, py)), &pen, None);
        draw_text(&mut pm, label, right + 8.0, py - 7.0, 2, [100, 100, 100]);
    }
    for c in &chart.curves {
        let pen = Pen {
            dash: c.dashed.then_some((10.0, 6.0)),
            ..Pen::new(c.colour, c.width)
        };
        for w in c.points.windows(2) {
            stroke(
                &mut pm,
                line_path((f.px(w[0].0), f.py(w[0].1)), (f.px(w[1].0), f.py(w[1].1))),
                &pen,
                None,
            );
        }
    }
    stroke(
        &mut pm,
        line_path((left, top), (left, bottom)),
        &Pen::new(INK, 2.0),
        None,
    );
    stroke(
        &mut pm,
        line_path((left, bottom), (right, bottom)),
        &Pen::new(INK, 2.0),
        None,
    );
    draw_text(&mut pm, &chart.title, left, 14.0, 3, INK);
    draw_text(
        &mut pm,
        &chart.x_label,
        (left + right) / 2.0 - text_width(&chart.x_label, 2) / 2.0,
        f.h - 26.0,
        2,
        INK,
    );
    draw_text(&mut pm, &chart.y_label, 8.0, top - 24.0, 2, INK);
    let mut ly = top + 40.0;
    for c in chart.curves.iter().filter(|c| !c.label.is_empty()) {
        fill_box(
            &mut pm,
            [right + 8.0, ly + 4.0, right + 30.0, ly + 8.0],
            c.colour,
            255,
            None,
        );
        draw_text(&mut pm, &c.label, right + 36.0, ly, 2, INK);
        ly += 24.0;
    }
    pm.encode_png()
        .map_err(|e| RenderError::Encode(e.to_string()))
}

/// The chart as an SVG document of `w` x `h` units.
pub fn chart_svg(chart: &Chart, w: u32, h: u32) -> Result<String, RenderError> {
    let f = Frame::new(chart, w, h)?;
    let hex = |c: [u8; 3]| format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let (left, right, top, bottom) = (MARGIN_L, f.w - MARGIN_R, MARGIN_T, f.h - MARGIN_B);
    let mut s = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="DejaVu Sans, Helvetica, Arial, sans-serif" font-size="14">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let (yt, ystep) = f.y_ticks();
    for v in &yt {
        let y = f.py(*v as f64);
        let _ = writeln!(
            s,
            r##"<line x1="{left}" y1="{y}" x2="{right}" y2="{y}" stroke="#e1e1e1"/>"##
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#,
            left - 8.0,
            y + 5.0,
            fmt_tick(*v, ystep)
        );
    }
    let (xt, xstep) = f.x_ticks();
    for v in &xt {
        let x = f.px(*v as f64);
        let _ = writeln!(
            s,
            r#"<text x="{x}" y="{}" text-anchor="middle">{}</text>"#,
            bottom + 22.0,
            fmt_tick(*v, xstep)
        );
    }
    for band in &chart.bands {
        let pts: Vec<String> = band
            .points
            .iter()
            .map(|p| (f.px(p.0), f.py(p.2)))
            .chain(band.points.iter().rev().map(|p| (f.px(p.0), f.py(p.1))))
            .map(|(x, y)| format!("{x:.1},{y:.1}"))
            .collect();
        let _ = writeln!(
            s,
            r#"<polygon points="{}" fill="{}" fill-opacity="0.25"/>"#,
            pts.join(" "),
            hex(band.colour)
        );
    }
    for (y, label) in &chart.guides {
        let py = f.py(*y);
        let _ = writeln!(
            s,
            r##"<line x1="{left}" y1="{py}" x2="{right}" y2="{py}" stroke="#787878" stroke-dasharray="8 6"/>"##
        );
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{}" fill="#646464">{}</text>"##,
            right + 8.0,
            py + 5.0,
            esc(label)
        );
    }
    for c in &chart.curves {
        let pts: Vec<String> = c
            .points
            .iter()
            .map(|p| format!("{:.1},{:.1}", f.px(p.0), f.py(p.1)))
            .collect();
        let dash = if c.dashed {
            r#" stroke-dasharray="10 6""#
        } else {
            ""
        };
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="{}"{dash}/>"#,
            pts.join(" "),
            hex(c.colour),
            c.width
        );
    }
    let _ = writeln!(
        s,
        r##"<path d="M{left},{top} V{bottom} H{right}" fill="none" stroke="#282828" stroke-width="2"/>"##
    );
    let _ = writeln!(
        s,
        r#"<text x="{left}" y="30" font-size="20">{}</text>"#,
        esc(&chart.title)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        (left + right) / 2.0,
        f.h - 16.0,
        esc(&chart.x_label)
    );
    let _ = writeln!(
        s,
        r#"<text x="8" y="{}">{}</text>"#,
        top - 14.0,
        esc(&chart.y_label)
    );
    let mut ly = top + 40.0;
    for c in chart.curves.iter().filter(|c| !c.label.is_empty()) {
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="22" height="4" fill="{}"/>"#,
            right + 8.0,
            ly + 4.0,
            hex(c.colour)
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}">{}</text>"#,
            right + 36.0,
            ly + 11.0,
            esc(&c.label)
        );
        ly += 24.0;
    }
    s.push_str("</svg>\n");
    Ok(s)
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
        let f = Frame::new(&chart(), 800, 500).unwrap();
        let (x, y) = (f.px(1.0).round() as u32, f.py(80.0).round() as u32);
        let c = pm.pixel(x, y).unwrap();
        assert!(
            c.blue() > 100 && c.red() < 100,
            "the curve passes through (1, 80): {c:?}"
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
        assert!(chart_png(&nan, 800, 500).is_ok());
    }
}
