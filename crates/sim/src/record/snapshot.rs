//! Figure-style PNG snapshots of the corridor: a top view above an exaggerated side
//! elevation, with a title line and a legend.
//!
//! Everything is drawn with tiny-skia, and labelled in the font embedded by
//! `record::text`, so that snapshots look identical on every machine and need
//! no system fonts or libraries.
//! The scene is plain data ([`SnapshotScene`]) so it can be built from a live world
//! or from a replay alike.

use tiny_skia::{
    FillRule, LineCap, LineJoin, Mask, Paint, Path, PathBuilder, Pixmap, Rect, Stroke, StrokeDash,
    Transform,
};

use super::text::{draw_text, text_width};

/// Kind of wall, for colouring.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WallKind {
    /// Corridor boundary wall.
    Side,
    /// Low wall that only a Snakebot can climb.
    Low,
    /// High wall, passable only through its gaps.
    High,
}

/// One axis-aligned wall box in world metres.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct WallBox {
    /// West edge.
    pub x_min: f32,
    /// East edge.
    pub x_max: f32,
    /// South edge.
    pub y_min: f32,
    /// North edge.
    pub y_max: f32,
    /// Height above the floor.
    pub height: f32,
    /// Height of its underside: 0 for a wall, above the floor for a lintel over
    /// a gap, which the top view draws see-through (replays written before
    /// lintels had none).
    #[serde(default)]
    pub bottom: f32,
    /// What the wall is, for colouring.
    pub kind: WallKind,
}

/// One robot as drawn.
#[derive(Clone, Debug)]
pub struct RobotMark {
    /// East position of the centre, metres.
    pub x: f32,
    /// North position of the centre, metres.
    pub y: f32,
    /// Height of the centre above the floor, metres.
    pub z: f32,
    /// Heading in radians, 0 = east (+x), counter-clockwise positive (north = +pi/2).
    pub heading: f32,
    /// Body radius, metres.
    pub radius: f32,
    /// Behaviour state 0..=4.
    pub state: u8,
    /// Impatience in [0, threshold], drawn as a ring whose arc fraction is impatience / threshold; None draws no ring.
    pub impatience: Option<(f32, f32)>,
    /// True for the head of a Snakebot (id 0), drawn with a distinct mark.
    pub head: bool,
    /// Index (into `robots`) of the robot whose rear connector this robot's front connector holds; drawn as a thick link line.
    pub linked_to: Option<usize>,
}

/// The pheromone field on its grid, row-major with x fastest: value of cell (i, j) is values[j * nx + i]; cell (i, j) covers x in [origin_x + i*cell, origin_x + (i+1)*cell), likewise y.
#[derive(Clone, Debug)]
pub struct HeatMap {
    /// Number of cells along x.
    pub nx: usize,
    /// Number of cells along y.
    pub ny: usize,
    /// Cell side, metres.
    pub cell: f32,
    /// West edge of cell column 0, metres.
    pub origin_x: f32,
    /// South edge of cell row 0, metres.
    pub origin_y: f32,
    /// Pheromone per cell, `nx * ny` of them.
    pub values: Vec<f32>,
    /// Whether each cell is blocked by a wall, `nx * ny` of them (missing entries count as free).
    pub wall: Vec<bool>,
    /// Value drawn at full colour; larger values saturate. (Typical: ~1000.)
    pub full_scale: f32,
}

/// Everything one snapshot shows; pure data, so it can be built from any world or a replay.
#[derive(Clone, Debug)]
pub struct SnapshotScene {
    /// Title line, e.g. "corridor  seed 1  t = 78.0 s".
    pub title: String,
    /// Corridor length along x, metres.
    pub arena_length: f32,
    /// Corridor width along y, metres.
    pub arena_width: f32,
    /// The x range to draw (whole arena by default: (0, arena_length)).
    pub view_x: (f32, f32),
    /// Walls, drawn in both views (side walls only in the top view).
    pub walls: Vec<WallBox>,
    /// Robots, drawn in both views.
    pub robots: Vec<RobotMark>,
    /// Pheromone field, drawn under everything in the top view.
    pub pheromone: Option<HeatMap>,
    /// Checkpoint positions and whether visited.
    pub checkpoints: Vec<(f32, f32, bool)>,
    /// x of the "cleared all obstacles" line, drawn as a dashed line, if any.
    pub cleared_x: Option<f32>,
}

impl SnapshotScene {
    /// An empty scene of the given corridor, viewing the whole of it.
    pub fn new(title: impl Into<String>, arena_length: f32, arena_width: f32) -> Self {
        Self {
            title: title.into(),
            arena_length,
            arena_width,
            view_x: (0.0, arena_length),
            walls: Vec::new(),
            robots: Vec::new(),
            pheromone: None,
            checkpoints: Vec::new(),
            cleared_x: None,
        }
    }
}

/// Why a snapshot could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The requested image is too small to hold the plot, or too large to allocate.
    #[error("image of {0}x{1} pixels cannot be allocated")]
    Size(u32, u32),
    /// The view's x range is empty, reversed or not finite.
    #[error("view x range {0} .. {1} is empty or not finite")]
    View(f32, f32),
    /// The corridor's width is not a positive finite number.
    #[error("arena width {0} is not a positive finite number")]
    Arena(f32),
    /// The PNG encoder failed.
    #[error("PNG encoding failed: {0}")]
    Encode(String),
    /// plotters could not draw a chart.
    #[error("drawing the chart failed: {0}")]
    Draw(String),
}

/// Legend names of the behaviour states, indexed by state.
pub const STATE_NAMES: [&str; 5] = [
    "0 swarming",
    "1 Snakebot",
    "2 ready to join",
    "3 initiating",
    "4 docked",
];

/// Fill colour of a behaviour state (Okabe-Ito, so the five stay distinct under the
/// common colour-vision deficiencies); unknown states are grey.
pub fn state_colour(state: u8) -> [u8; 3] {
    match state {
        0 => [86, 180, 233], // sky blue
        1 => [213, 94, 0],   // vermillion
        2 => [0, 158, 115],  // bluish green
        3 => [240, 228, 66], // yellow
        4 => [0, 114, 178],  // blue
        _ => [150, 150, 150],
    }
}

/// Colour of a pheromone level `t` in [0, 1] (clamped): a single-hue lavender-to-indigo
/// ramp, monotone in lightness, chosen so no level looks like a state colour or a wall.
pub fn pheromone_colour(t: f32) -> [u8; 3] {
    const STOPS: [[f32; 3]; 5] = [
        [236.0, 232.0, 246.0],
        [200.0, 192.0, 228.0],
        [158.0, 140.0, 204.0],
        [112.0, 80.0, 168.0],
        [62.0, 18.0, 118.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let pos = t * (STOPS.len() - 1) as f32;
    let i = (pos.floor() as usize).min(STOPS.len() - 2);
    let f = pos - i as f32;
    let mut out = [0u8; 3];
    for (k, o) in out.iter_mut().enumerate() {
        *o = (STOPS[i][k] + (STOPS[i + 1][k] - STOPS[i][k]) * f).round() as u8;
    }
    out
}

/// Draws the scene as a PNG image `width_px` wide (height follows from the view's aspect ratio plus the elevation, title and legend bands).
pub fn render_png(scene: &SnapshotScene, width_px: u32) -> Result<Vec<u8>, RenderError> {
    let pixmap = render_pixmap(scene, width_px)?;
    pixmap
        .encode_png()
        .map_err(|e| RenderError::Encode(e.to_string()))
}

/// Draws the scene into a pixmap, for callers that want to compose or inspect the
/// image before (or instead of) encoding it; same layout as [`render_png`].
pub fn render_pixmap(scene: &SnapshotScene, width_px: u32) -> Result<Pixmap, RenderError> {
    let lay = Layout::new(scene, width_px)?;
    let mut pm = Pixmap::new(lay.w, lay.h).ok_or(RenderError::Size(lay.w, lay.h))?;
    pm.fill(tiny_skia::Color::WHITE);
    draw_title(&mut pm, scene, &lay);
    draw_top_view(&mut pm, scene, &lay);
    draw_x_axis(&mut pm, &lay);
    draw_side_view(&mut pm, scene, &lay);
    draw_legend(&mut pm, &lay);
    Ok(pm)
}

// ---------------------------------------------------------------------------------
// Palette.

const TEXT: [u8; 3] = [25, 25, 25];
const MUTED: [u8; 3] = [105, 105, 105];
const FLOOR: [u8; 3] = [244, 243, 238];
const FRAME: [u8; 3] = [120, 120, 120];
const GRID: [u8; 3] = [228, 228, 228];
const OUTLINE: [u8; 3] = [20, 20, 20];
const LINK: [u8; 3] = [35, 35, 35];
const WALL_SIDE: [u8; 3] = [96, 106, 120];
const WALL_LOW: [u8; 3] = [196, 140, 72];
const WALL_HIGH: [u8; 3] = [40, 44, 52];
const HEAT_WALL: [u8; 3] = [186, 190, 198];
const GROUND: [u8; 3] = [214, 210, 200];
const RING_TRACK: [u8; 3] = [200, 200, 200];

fn wall_colour(kind: WallKind) -> [u8; 3] {
    match kind {
        WallKind::Side => WALL_SIDE,
        WallKind::Low => WALL_LOW,
        WallKind::High => WALL_HIGH,
    }
}

fn wall_name(kind: WallKind) -> &'static str {
    match kind {
        WallKind::Side => "side wall",
        WallKind::Low => "low wall",
        WallKind::High => "high wall",
    }
}

// ---------------------------------------------------------------------------------
// Layout: computed once, before the pixmap exists, because the image height depends
// on the legend's wrapping and on the chosen vertical exaggeration.

/// Widest or tallest image we agree to allocate; beyond this a caller has almost
/// certainly passed a degenerate view rather than asked for a poster.
const MAX_SIDE: u32 = 16_384;
/// The most pixels an image may have, so a bad size is an error, not an allocation failure.
pub(super) const MAX_PIXELS: u64 = 64 * 1024 * 1024;

struct Layout {
    w: u32,
    h: u32,
    /// Font scale: one font pixel is `s` image pixels.
    s: u32,
    /// `s` as f32, the unit for paddings so everything grows with the image.
    u: f32,
    left: f32,
    right: f32,
    x0: f32,
    x1: f32,
    /// Image pixels per metre, both axes of the top view and x of the side view.
    ppm: f32,
    title_y: f32,
    tv_label_y: f32,
    tv_top: f32,
    /// North edge of the top view in metres; beyond the corridor when a side wall lies outside it.
    y_hi: f32,
    tv_bottom: f32,
    sv_label_y: f32,
    sv_top: f32,
    sv_ground: f32,
    /// Vertical exaggeration of the side view.
    zk: u32,
    z_max: f32,
    legend: Vec<PlacedItem>,
    min_robot_r: f32,
}

impl Layout {
    fn new(scene: &SnapshotScene, width_px: u32) -> Result<Self, RenderError> {
        let (x0, x1) = scene.view_x;
        if !(x0.is_finite() && x1.is_finite() && x1 > x0) {
            return Err(RenderError::View(x0, x1));
        }
        let aw = scene.arena_width;
        if !(aw.is_finite() && aw > 0.0) {
            return Err(RenderError::Arena(aw));
        }
        if width_px == 0 || width_px > MAX_SIDE {
            return Err(RenderError::Size(width_px, 0));
        }
        let w = width_px;
        let s = ((w as f32 / 750.0).round() as u32).clamp(1, 4);
        let u = s as f32;
        let adv = 6.0 * u;
        let left = (5.0 * adv + 3.0 * u).round();
        let right = w as f32 - (2.5 * adv).round();
        if right - left < 16.0 {
            return Err(RenderError::Size(w, 0));
        }
        let ppm = (right - left) / (x1 - x0);
        if !(ppm.is_finite() && ppm > 0.0) {
            return Err(RenderError::View(x0, x1));
        }

        // Side walls usually sit just outside [0, width]; widen the view to show them,
        // but not so far that a stray wall squashes the corridor.
        let mut y_lo = 0.0f32;
        let mut y_hi = aw;
        for wall in &scene.walls {
            if wall.y_min.is_finite() && wall.y_max.is_finite() {
                y_lo = y_lo.min(wall.y_min.max(-0.25 * aw));
                y_hi = y_hi.max(wall.y_max.min(1.25 * aw));
            }
        }

        let mut z_max = 0.05f32;
        for wall in &scene.walls {
            if wall.kind != WallKind::Side && wall.height.is_finite() {
                z_max = z_max.max(wall.height.min(10.0));
            }
        }
        for r in &scene.robots {
            let top = r.z + r.radius;
            if top.is_finite() {
                z_max = z_max.max(top.min(10.0));
            }
        }
        z_max *= 1.12;
        // Exaggerate until the band is about as tall as a short figure panel; integer
        // factors keep the "height xN" label honest and easy to read.
        let target = (w as f32 * 0.085).clamp(60.0, 300.0);
        let mut zk = 1;
        for k in [2u32, 3, 4, 5, 6, 8, 10, 15, 20, 30, 50] {
            if z_max * ppm * k as f32 <= target {
                zk = k;
            }
        }

        let ts = (s + 1) as f32;
        let mut y = 3.0 * u;
        let title_y = y;
        y += 9.0 * ts + 2.0 * u;
        let tv_label_y = y;
        y += 9.0 * u + 3.0 * u;
        let tv_top = y.round();
        let tv_bottom = (tv_top + (y_hi - y_lo) * ppm).round();
        y = tv_bottom + 3.5 * u + 7.0 * u + 5.0 * u;
        let sv_label_y = y;
        y += 9.0 * u + 3.0 * u;
        let sv_top = y.round();
        let sv_ground = (sv_top + z_max * ppm * zk as f32).round();
        y = sv_ground + 3.0 * u + 8.0 * u;

        let items = legend_items(scene);
        let (legend, legend_h) = place_legend(&items, left, right, y, s);
        y += legend_h + 3.0 * u;

        if !y.is_finite() || y > MAX_SIDE as f32 {
            return Err(RenderError::Size(w, y.min(u32::MAX as f32) as u32));
        }
        let h = y.ceil() as u32;
        if w as u64 * h as u64 > MAX_PIXELS {
            return Err(RenderError::Size(w, h));
        }
        Ok(Self {
            w,
            h,
            s,
            u,
            left,
            right,
            x0,
            x1,
            ppm,
            title_y,
            tv_label_y,
            tv_top,
            y_hi,
            tv_bottom,
            sv_label_y,
            sv_top,
            sv_ground,
            zk,
            z_max,
            legend,
            min_robot_r: (1.0 * u).max(3.0),
        })
    }

    fn px_x(&self, x: f32) -> f32 {
        self.left + (x - self.x0) * self.ppm
    }

    /// Top view: north is up, so larger y is a smaller pixel row.
    fn top_px(&self, x: f32, y: f32) -> (f32, f32) {
        (self.px_x(x), self.tv_top + (self.y_hi - y) * self.ppm)
    }

    fn side_px(&self, x: f32, z: f32) -> (f32, f32) {
        (self.px_x(x), self.sv_ground - z * self.ppm * self.zk as f32)
    }

    fn robot_r(&self, radius: f32) -> f32 {
        let r = radius * self.ppm;
        if r.is_finite() && r > self.min_robot_r {
            r.min(self.w as f32)
        } else {
            self.min_robot_r
        }
    }

    fn clip_mask(&self, top: f32, bottom: f32) -> Option<Mask> {
        let mut mask = Mask::new(self.w, self.h)?;
        let rect = Rect::from_ltrb(self.left, top.max(0.0), self.right, bottom)?;
        mask.fill_path(
            &PathBuilder::from_rect(rect),
            FillRule::Winding,
            false,
            Transform::identity(),
        );
        Some(mask)
    }
}

// ---------------------------------------------------------------------------------
// Drawing primitives. All of them quietly skip non-finite or empty geometry so that a
// single bad robot never costs the whole snapshot.

fn paint(c: [u8; 3], alpha: u8) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(c[0], c[1], c[2], alpha);
    p.anti_alias = true;
    p
}

fn fill_path(pm: &mut Pixmap, path: Option<Path>, c: [u8; 3], alpha: u8, mask: Option<&Mask>) {
    if let Some(path) = path {
        pm.fill_path(
            &path,
            &paint(c, alpha),
            FillRule::Winding,
            Transform::identity(),
            mask,
        );
    }
}

/// Pixel-aligned rectangle without anti-aliasing, so that neighbouring heat-map cells
/// and wall bars share edges without faint seams.
fn fill_box(pm: &mut Pixmap, ltrb: [f32; 4], c: [u8; 3], alpha: u8, mask: Option<&Mask>) {
    let [l, t, r, b] = ltrb.map(f32::round);
    if let Some(rect) = Rect::from_ltrb(l, t, r, b) {
        let mut p = paint(c, alpha);
        p.anti_alias = false;
        pm.fill_rect(rect, &p, Transform::identity(), mask);
    }
}

struct Pen {
    colour: [u8; 3],
    alpha: u8,
    width: f32,
    dash: Option<(f32, f32)>,
}

impl Pen {
    fn new(colour: [u8; 3], width: f32) -> Self {
        Self {
            colour,
            alpha: 255,
            width,
            dash: None,
        }
    }
}

fn stroke(pm: &mut Pixmap, path: Option<Path>, pen: &Pen, mask: Option<&Mask>) {
    let Some(path) = path else { return };
    if !(pen.width.is_finite() && pen.width > 0.0) {
        return;
    }
    let mut st = Stroke {
        width: pen.width,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        ..Stroke::default()
    };
    if let Some((on, off)) = pen.dash {
        st.line_cap = LineCap::Butt;
        st.dash = StrokeDash::new(vec![on, off], 0.0);
    }
    pm.stroke_path(
        &path,
        &paint(pen.colour, pen.alpha),
        &st,
        Transform::identity(),
        mask,
    );
}

fn line_path(a: (f32, f32), b: (f32, f32)) -> Option<Path> {
    if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
        return None;
    }
    let mut pb = PathBuilder::new();
    pb.move_to(a.0, a.1);
    pb.line_to(b.0, b.1);
    pb.finish()
}

fn circle_path(cx: f32, cy: f32, r: f32) -> Option<Path> {
    if cx.is_finite() && cy.is_finite() && r.is_finite() && r > 0.0 {
        PathBuilder::from_circle(cx, cy, r)
    } else {
        None
    }
}

fn polygon_path(pts: &[(f32, f32)]) -> Option<Path> {
    if pts.iter().any(|p| !(p.0.is_finite() && p.1.is_finite())) {
        return None;
    }
    let (first, rest) = pts.split_first()?;
    let mut pb = PathBuilder::new();
    pb.move_to(first.0, first.1);
    for p in rest {
        pb.line_to(p.0, p.1);
    }
    pb.close();
    pb.finish()
}

/// Arc clockwise on screen from 12 o'clock, as a polyline: tiny-skia has no arc
/// primitive and a polyline is indistinguishable at these sizes.
fn arc_path(cx: f32, cy: f32, r: f32, fraction: f32) -> Option<Path> {
    if !(fraction.is_finite() && fraction > 0.0) {
        return None;
    }
    let fraction = fraction.min(1.0);
    let n = ((64.0 * fraction).ceil() as usize).max(2);
    let mut pb = PathBuilder::new();
    for k in 0..=n {
        let a = std::f32::consts::TAU * fraction * k as f32 / n as f32;
        let (x, y) = (cx + r * a.sin(), cy - r * a.cos());
        if k == 0 {
            pb.move_to(x, y);
        } else {
            pb.line_to(x, y);
        }
    }
    pb.finish()
}

/// Downward triangle just above a robot: readable even when the robot is 7 px wide,
/// and unlike an extra ring it cannot be confused with the impatience ring.
fn head_marker(pm: &mut Pixmap, cx: f32, top: f32, size: f32) {
    let w = size * 0.65;
    let tri = [(cx, top), (cx - w, top - size), (cx + w, top - size)];
    stroke(
        pm,
        polygon_path(&tri),
        &Pen::new([255, 255, 255], (size * 0.25).max(1.5)),
        None,
    );
    fill_path(pm, polygon_path(&tri), OUTLINE, 255, None);
}

// ---------------------------------------------------------------------------------
// Axes.

/// Smallest 1-2-5 step not below `min_step`, so tick labels never collide.
fn nice_step(min_step: f32) -> f32 {
    if !(min_step.is_finite() && min_step > 0.0) {
        return 1.0;
    }
    let mag = 10f32.powf(min_step.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * mag >= min_step {
            return m * mag;
        }
    }
    10.0 * mag
}

fn fmt_tick(v: f32, step: f32) -> String {
    let decimals = if step >= 0.999 {
        0
    } else {
        (-(step.log10()).floor()).clamp(1.0, 4.0) as usize
    };
    let mut s = format!("{v:.decimals$}");
    // "1.0" next to "0.5" and "-0" both read as noise in a figure.
    if s.contains('.') {
        s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    if s == "-0" { "0".to_string() } else { s }
}

/// Tick values from `lo` to `hi` inclusive; bounded so a tiny step never loops forever.
fn ticks(lo: f32, hi: f32, step: f32) -> Vec<f32> {
    let mut out = Vec::new();
    if !(lo.is_finite() && hi.is_finite() && step.is_finite() && step > 0.0) {
        return out;
    }
    let first = (lo / step - 1e-3).ceil() as i64;
    let last = (hi / step + 1e-3).floor() as i64;
    if last - first > 1000 {
        return out;
    }
    for k in first..=last {
        out.push(k as f32 * step);
    }
    out
}

fn draw_title(pm: &mut Pixmap, scene: &SnapshotScene, lay: &Layout) {
    draw_text(pm, &scene.title, lay.left, lay.title_y, lay.s + 1, TEXT);
    let span = format!("x {:.1} to {:.1} m", lay.x0, lay.x1);
    let sw = text_width(&span, lay.s);
    draw_text(
        pm,
        &span,
        lay.right - sw,
        lay.title_y + 2.0 * lay.u,
        lay.s,
        MUTED,
    );
}

fn draw_x_axis(pm: &mut Pixmap, lay: &Layout) {
    let u = lay.u;
    let step = nice_step(4.5 * 6.0 * u / lay.ppm);
    for x in ticks(lay.x0, lay.x1, step) {
        let px = lay.px_x(x).round() + 0.5;
        stroke(
            pm,
            line_path((px, lay.tv_bottom), (px, lay.tv_bottom + 2.5 * u)),
            &Pen::new(FRAME, 1.0),
            None,
        );
        let label = fmt_tick(x, step);
        let tw = text_width(&label, lay.s);
        let lx = (px - tw / 2.0).clamp(0.0, lay.w as f32 - tw);
        draw_text(pm, &label, lx, lay.tv_bottom + 3.5 * u, lay.s, TEXT);
    }
}

// ---------------------------------------------------------------------------------
// Top view.

fn draw_top_view(pm: &mut Pixmap, scene: &SnapshotScene, lay: &Layout) {
    let u = lay.u;
    draw_text(
        pm,
        "top view (north up), x and y in m",
        lay.left,
        lay.tv_label_y,
        lay.s,
        MUTED,
    );
    let Some(mask) = lay.clip_mask(lay.tv_top - 4.0 * u, lay.tv_bottom + 2.0 * u) else {
        return;
    };
    let strict = lay.clip_mask(lay.tv_top, lay.tv_bottom);
    let strict = strict.as_ref().unwrap_or(&mask);

    let (l, t) = lay.top_px(lay.x0.max(0.0), scene.arena_width);
    let (r, b) = lay.top_px(lay.x1.min(scene.arena_length.max(lay.x0)), 0.0);
    fill_box(pm, [l, t, r, b], FLOOR, 255, Some(strict));

    if let Some(heat) = &scene.pheromone {
        draw_heat(pm, heat, lay, strict);
    }

    // y ticks: the corridor is only ~1 m wide, so 0 and the far wall suffice unless zoomed.
    let ystep = nice_step(10.0 * u / lay.ppm);
    for y in ticks(0.0, scene.arena_width, ystep) {
        let (_, py) = lay.top_px(lay.x0, y);
        let py = py.round() + 0.5;
        stroke(
            pm,
            line_path((lay.left - 2.5 * u, py), (lay.left, py)),
            &Pen::new(FRAME, 1.0),
            None,
        );
        let label = fmt_tick(y, ystep);
        let tw = text_width(&label, lay.s);
        let ty = (py - 3.5 * u).clamp(lay.tv_top - 3.5 * u, lay.tv_bottom - 3.5 * u);
        draw_text(pm, &label, lay.left - 3.5 * u - tw, ty, lay.s, TEXT);
    }

    for wall in &scene.walls {
        let (l, t) = lay.top_px(wall.x_min, wall.y_max);
        let (r, b) = lay.top_px(wall.x_max, wall.y_min);
        // Thin walls must not vanish at whole-corridor scale.
        let (l, r) = widen(l, r, 2.0);
        let (t, b) = widen(t, b, 2.0);
        // A lintel is drawn see-through: robots pass under it.
        let alpha = if wall.bottom > 0.0 { 90 } else { 255 };
        fill_box(
            pm,
            [l, t, r, b],
            wall_colour(wall.kind),
            alpha,
            Some(strict),
        );
    }

    for &(x, y, visited) in &scene.checkpoints {
        let (cx, cy) = lay.top_px(x, y);
        checkpoint_mark(pm, cx, cy, 2.2 * u, visited, Some(strict));
    }

    if let Some(cx) = scene.cleared_x {
        let px = lay.px_x(cx);
        stroke(
            pm,
            line_path((px, lay.tv_top), (px, lay.tv_bottom)),
            &Pen {
                dash: Some((3.0 * u, 2.0 * u)),
                ..Pen::new(OUTLINE, (0.7 * u).max(1.5))
            },
            Some(strict),
        );
    }

    let centres: Vec<(f32, f32)> = scene.robots.iter().map(|r| lay.top_px(r.x, r.y)).collect();
    draw_links(pm, scene, &centres, lay, true, &mask);
    let mut order: Vec<usize> = (0..scene.robots.len()).collect();
    order.sort_by(|&a, &b| scene.robots[a].z.total_cmp(&scene.robots[b].z));
    for &i in &order {
        let rb = &scene.robots[i];
        let (cx, cy) = centres[i];
        if !(cx.is_finite() && cy.is_finite()) {
            continue;
        }
        let r = lay.robot_r(rb.radius);
        robot_disc(pm, (cx, cy), (r, r), rb.state, Some(&mask));
        if rb.heading.is_finite() {
            let (dx, dy) = (rb.heading.cos(), -rb.heading.sin());
            stroke(
                pm,
                line_path(
                    (cx + dx * 0.45 * r, cy + dy * 0.45 * r),
                    (cx + dx * 0.9 * r, cy + dy * 0.9 * r),
                ),
                &Pen::new(OUTLINE, (0.2 * r).max(1.0)),
                Some(&mask),
            );
        }
    }
    draw_links(pm, scene, &centres, lay, false, &mask);
    for &i in &order {
        let rb = &scene.robots[i];
        let (cx, cy) = centres[i];
        let r = lay.robot_r(rb.radius);
        let ring = impatience_ring(pm, (cx, cy), r, rb.impatience, Some(&mask));
        if rb.head && cx >= lay.left && cx <= lay.right && cy.is_finite() {
            head_marker(pm, cx, cy - ring - 0.5 * u, (0.8 * r).max(2.8 * u));
        }
    }

    let frame = Rect::from_ltrb(
        lay.left - 0.5,
        lay.tv_top - 0.5,
        lay.right + 0.5,
        lay.tv_bottom + 0.5,
    );
    stroke(
        pm,
        frame.map(PathBuilder::from_rect),
        &Pen::new(FRAME, 1.0),
        None,
    );
}

fn widen(a: f32, b: f32, min: f32) -> (f32, f32) {
    if b - a < min {
        let m = 0.5 * (a + b);
        (m - 0.5 * min, m + 0.5 * min)
    } else {
        (a, b)
    }
}

fn draw_heat(pm: &mut Pixmap, heat: &HeatMap, lay: &Layout, mask: &Mask) {
    let Some(n) = heat.nx.checked_mul(heat.ny) else {
        return;
    };
    if n == 0 || heat.values.len() != n || !(heat.cell.is_finite() && heat.cell > 0.0) {
        return;
    }
    if !(heat.origin_x.is_finite() && heat.origin_y.is_finite()) {
        return;
    }
    let full = if heat.full_scale.is_finite() && heat.full_scale > 0.0 {
        heat.full_scale
    } else {
        // Without a usable scale, fall back to the field's own maximum so it still shows.
        let m = heat
            .values
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f32::max);
        if m > 0.0 { m } else { return }
    };
    // Only the columns inside the view, so a huge grid costs no more than the view.
    let col = |x: f32| ((x - heat.origin_x) / heat.cell).clamp(0.0, heat.nx as f32) as usize;
    let (i0, i1) = (
        col(lay.x0).saturating_sub(1),
        (col(lay.x1) + 1).min(heat.nx),
    );
    for j in 0..heat.ny {
        let y_lo = heat.origin_y + j as f32 * heat.cell;
        for i in i0..i1 {
            let k = j * heat.nx + i;
            let x_lo = heat.origin_x + i as f32 * heat.cell;
            let (l, t) = lay.top_px(x_lo, y_lo + heat.cell);
            let (r, b) = lay.top_px(x_lo + heat.cell, y_lo);
            if heat.wall.get(k).copied().unwrap_or(false) {
                fill_box(pm, [l, t, r, b], HEAT_WALL, 255, Some(mask));
                continue;
            }
            let v = heat.values[k];
            if v.is_finite() && v > full * 1e-3 {
                fill_box(
                    pm,
                    [l, t, r, b],
                    pheromone_colour(v / full),
                    255,
                    Some(mask),
                );
            }
        }
    }
}

fn checkpoint_mark(pm: &mut Pixmap, cx: f32, cy: f32, h: f32, visited: bool, mask: Option<&Mask>) {
    let d = [(cx, cy - h), (cx + h, cy), (cx, cy + h), (cx - h, cy)];
    // White halo: the visited mark is black and often sits on the darkest pheromone.
    stroke(
        pm,
        polygon_path(&d),
        &Pen::new([255, 255, 255], (0.35 * h).max(1.0) + 2.0),
        mask,
    );
    if visited {
        fill_path(pm, polygon_path(&d), OUTLINE, 255, mask);
    } else {
        fill_path(pm, polygon_path(&d), [255, 255, 255], 255, mask);
    }
    stroke(
        pm,
        polygon_path(&d),
        &Pen::new(OUTLINE, (0.35 * h).max(1.0)),
        mask,
    );
}

fn robot_disc(pm: &mut Pixmap, c: (f32, f32), r: (f32, f32), state: u8, mask: Option<&Mask>) {
    let Some(oval) = Rect::from_ltrb(c.0 - r.0, c.1 - r.1, c.0 + r.0, c.1 + r.1) else {
        return;
    };
    let path = PathBuilder::from_oval(oval);
    fill_path(pm, path.clone(), state_colour(state), 255, mask);
    let w = (0.14 * r.0.min(r.1)).clamp(1.0, 2.5);
    stroke(pm, path, &Pen::new(OUTLINE, w), mask);
}

/// Returns how far above the centre the ring reaches (the robot's radius without a
/// ring), so the head marker can sit clear of it.
fn impatience_ring(
    pm: &mut Pixmap,
    c: (f32, f32),
    r: f32,
    imp: Option<(f32, f32)>,
    mask: Option<&Mask>,
) -> f32 {
    let Some((value, threshold)) = imp else {
        return r;
    };
    if !(c.0.is_finite() && c.1.is_finite() && threshold.is_finite() && threshold > 0.0) {
        return r;
    }
    let rr = r + (0.3 * r).max(2.0);
    let width = (0.22 * r).clamp(1.3, 3.0);
    stroke(
        pm,
        circle_path(c.0, c.1, rr),
        &Pen::new(RING_TRACK, width),
        mask,
    );
    stroke(
        pm,
        arc_path(c.0, c.1, rr, value / threshold),
        &Pen::new([160, 20, 60], width),
        mask,
    );
    rr + width / 2.0
}

/// Draws the docking links: `under` is the thick bar beneath the discs that shows the
/// connection at zoomed scales; the thin spine drawn over them keeps a chain visible at
/// whole-corridor scale, where neighbouring 7 px discs hide the bar entirely.
fn draw_links(
    pm: &mut Pixmap,
    scene: &SnapshotScene,
    centres: &[(f32, f32)],
    lay: &Layout,
    under: bool,
    mask: &Mask,
) {
    for (i, rb) in scene.robots.iter().enumerate() {
        let Some(j) = rb.linked_to else { continue };
        if j == i || j >= centres.len() {
            continue;
        }
        let r = lay
            .robot_r(rb.radius)
            .min(lay.robot_r(scene.robots[j].radius));
        let pen = if under {
            Pen::new(LINK, (0.7 * r).max(2.0))
        } else {
            Pen::new(LINK, (0.16 * r).max(1.0))
        };
        stroke(pm, line_path(centres[i], centres[j]), &pen, Some(mask));
    }
}

// ---------------------------------------------------------------------------------
// Side elevation.

fn draw_side_view(pm: &mut Pixmap, scene: &SnapshotScene, lay: &Layout) {
    let u = lay.u;
    draw_text(
        pm,
        &format!("side view (looking north), z in cm, height x{}", lay.zk),
        lay.left,
        lay.sv_label_y,
        lay.s,
        MUTED,
    );
    let Some(mask) = lay.clip_mask(lay.sv_top - 4.0 * u, lay.sv_ground + 3.0 * u) else {
        return;
    };
    let zscale = lay.ppm * lay.zk as f32;
    let zstep = nice_step(9.0 * u / zscale).max(0.01);
    for z in ticks(0.0, lay.z_max, zstep) {
        let py = lay.side_px(lay.x0, z).1.round() + 0.5;
        if z > 0.0 {
            stroke(
                pm,
                line_path((lay.left, py), (lay.right, py)),
                &Pen::new(GRID, 1.0),
                None,
            );
        }
        let label = fmt_tick(z * 100.0, zstep * 100.0);
        let tw = text_width(&label, lay.s);
        stroke(
            pm,
            line_path((lay.left - 2.5 * u, py), (lay.left, py)),
            &Pen::new(FRAME, 1.0),
            None,
        );
        draw_text(
            pm,
            &label,
            lay.left - 3.5 * u - tw,
            py - 3.5 * u,
            lay.s,
            TEXT,
        );
    }
    fill_box(
        pm,
        [lay.left, lay.sv_ground, lay.right, lay.sv_ground + 3.0 * u],
        GROUND,
        255,
        None,
    );

    // Low walls first: a high wall in front hides a low one behind it, as a camera would show.
    for kind in [WallKind::Low, WallKind::High] {
        for wall in scene.walls.iter().filter(|w| w.kind == kind) {
            if !wall.height.is_finite() {
                continue;
            }
            let (l, t) = lay.side_px(wall.x_min, wall.height.min(lay.z_max));
            let (r, b) = lay.side_px(wall.x_max, wall.bottom.min(lay.z_max));
            let (l, r) = widen(l, r, 2.0);
            fill_box(pm, [l, t, r, b], wall_colour(kind), 235, Some(&mask));
        }
    }
    stroke(
        pm,
        line_path(
            (lay.left, lay.sv_ground + 0.5),
            (lay.right, lay.sv_ground + 0.5),
        ),
        &Pen::new(FRAME, 1.0),
        None,
    );

    if let Some(cx) = scene.cleared_x {
        let px = lay.px_x(cx);
        stroke(
            pm,
            line_path((px, lay.sv_top), (px, lay.sv_ground)),
            &Pen {
                dash: Some((3.0 * u, 2.0 * u)),
                ..Pen::new(OUTLINE, (0.7 * u).max(1.5))
            },
            Some(&mask),
        );
        if px >= lay.left && px <= lay.right {
            let tw = text_width("cleared", lay.s);
            let lx = if px + 1.5 * u + tw <= lay.right {
                px + 1.5 * u
            } else {
                px - 1.5 * u - tw
            };
            draw_text(pm, "cleared", lx, lay.sv_top, lay.s, TEXT);
        }
    }

    let centres: Vec<(f32, f32)> = scene.robots.iter().map(|r| lay.side_px(r.x, r.z)).collect();
    draw_side_links(pm, scene, &centres, lay, &mask);
    let mut order: Vec<usize> = (0..scene.robots.len()).collect();
    // Draw the southmost last: looking north, it is nearest the viewer.
    order.sort_by(|&a, &b| scene.robots[b].y.total_cmp(&scene.robots[a].y));
    for &i in &order {
        let rb = &scene.robots[i];
        let (cx, cy) = centres[i];
        if !(cx.is_finite() && cy.is_finite()) {
            continue;
        }
        let rx = lay.robot_r(rb.radius);
        let ry = (rb.radius * zscale).max(rx);
        let ry = if ry.is_finite() {
            ry.min(lay.h as f32)
        } else {
            rx
        };
        robot_disc(pm, (cx, cy), (rx, ry), rb.state, Some(&mask));
        if rb.head && cx >= lay.left && cx <= lay.right {
            head_marker(pm, cx, cy - ry - 1.0 * u, (0.8 * rx).max(2.8 * u));
        }
    }
    let frame = Rect::from_ltrb(
        lay.left - 0.5,
        lay.sv_top - 0.5,
        lay.right + 0.5,
        lay.sv_ground + 3.0 * u,
    );
    stroke(
        pm,
        frame.map(PathBuilder::from_rect),
        &Pen::new(FRAME, 1.0),
        None,
    );
}

fn draw_side_links(
    pm: &mut Pixmap,
    scene: &SnapshotScene,
    centres: &[(f32, f32)],
    lay: &Layout,
    mask: &Mask,
) {
    for (i, rb) in scene.robots.iter().enumerate() {
        let Some(j) = rb.linked_to else { continue };
        if j == i || j >= centres.len() {
            continue;
        }
        let r = lay.robot_r(rb.radius);
        stroke(
            pm,
            line_path(centres[i], centres[j]),
            &Pen::new(LINK, (0.6 * r).max(2.0)),
            Some(mask),
        );
    }
}

// ---------------------------------------------------------------------------------
// Legend: a flow layout of swatch + label items that wraps to the image width, with
// the state colours always on a row of their own so they are found first.

#[derive(Clone, Debug)]
enum LegendItem {
    State(u8),
    Head,
    Impatience,
    Link,
    Checkpoint(bool),
    Wall(WallKind),
    Cleared,
    WallCell,
    ColourBar(f32),
    Break,
}

#[derive(Clone, Debug)]
struct PlacedItem {
    item: LegendItem,
    x: f32,
    y: f32,
}

/// Keys for what the view actually shows (plus all five states, always, so colours
/// mean the same in every snapshot of a run): a key for an absent mark only misleads.
fn legend_items(scene: &SnapshotScene) -> Vec<LegendItem> {
    let (x0, x1) = scene.view_x;
    let seen = |lo: f32, hi: f32| hi >= x0 && lo <= x1;
    let mut items: Vec<LegendItem> = (0..5).map(LegendItem::State).collect();
    if let Some(h) = &scene.pheromone {
        items.push(LegendItem::ColourBar(h.full_scale));
    }
    items.push(LegendItem::Break);
    if scene.robots.iter().any(|r| r.head) {
        items.push(LegendItem::Head);
    }
    if scene.robots.iter().any(|r| r.linked_to.is_some()) {
        items.push(LegendItem::Link);
    }
    if scene.robots.iter().any(|r| r.impatience.is_some()) {
        items.push(LegendItem::Impatience);
    }
    for visited in [false, true] {
        if scene
            .checkpoints
            .iter()
            .any(|c| c.2 == visited && seen(c.0, c.0))
        {
            items.push(LegendItem::Checkpoint(visited));
        }
    }
    for kind in [WallKind::Low, WallKind::High, WallKind::Side] {
        if scene
            .walls
            .iter()
            .any(|w| w.kind == kind && seen(w.x_min, w.x_max))
        {
            items.push(LegendItem::Wall(kind));
        }
    }
    if scene
        .pheromone
        .as_ref()
        .is_some_and(|h| h.wall.iter().any(|&w| w))
    {
        items.push(LegendItem::WallCell);
    }
    if scene.cleared_x.is_some_and(|x| seen(x, x)) {
        items.push(LegendItem::Cleared);
    }
    items
}

fn legend_label(item: &LegendItem) -> String {
    match item {
        LegendItem::State(s) => STATE_NAMES[*s as usize % 5].to_string(),
        LegendItem::Head => "chain head".into(),
        LegendItem::Impatience => "impatience".into(),
        LegendItem::Link => "docked link".into(),
        LegendItem::Checkpoint(false) => "checkpoint".into(),
        LegendItem::Checkpoint(true) => "visited".into(),
        LegendItem::Wall(k) => wall_name(*k).into(),
        LegendItem::Cleared => "cleared".into(),
        LegendItem::WallCell => "wall cell".into(),
        LegendItem::ColourBar(_) => "pheromone".into(),
        LegendItem::Break => String::new(),
    }
}

const SWATCH_W: f32 = 11.0;
const BAR_W: f32 = 100.0;
const ROW_H: f32 = 17.0;

fn item_width(item: &LegendItem, s: u32) -> f32 {
    let u = s as f32;
    let text = text_width(&legend_label(item), s);
    match item {
        LegendItem::Break => 0.0,
        LegendItem::ColourBar(_) => text + 3.0 * u + BAR_W * u + 3.0 * u,
        _ => SWATCH_W * u + 2.5 * u + text,
    }
}

fn place_legend(
    items: &[LegendItem],
    x_lo: f32,
    x_hi: f32,
    top: f32,
    s: u32,
) -> (Vec<PlacedItem>, f32) {
    let u = s as f32;
    let gap = 8.0 * u;
    let mut placed = Vec::new();
    let (mut x, mut y) = (x_lo, top);
    let mut row_used = false;
    for item in items {
        if let LegendItem::Break = item {
            if row_used {
                x = x_lo;
                y += ROW_H * u;
                row_used = false;
            }
            continue;
        }
        let w = item_width(item, s);
        // The colour bar is a different kind of key; set it apart from the swatches.
        if let LegendItem::ColourBar(_) = item {
            x += 6.0 * u;
        }
        if row_used && x + w > x_hi {
            x = x_lo;
            y += ROW_H * u;
        }
        placed.push(PlacedItem {
            item: item.clone(),
            x,
            y,
        });
        x += w + gap;
        row_used = true;
    }
    let h = if row_used {
        y - top + ROW_H * u
    } else {
        y - top
    };
    (placed, h)
}

fn draw_legend(pm: &mut Pixmap, lay: &Layout) {
    let (s, u) = (lay.s, lay.u);
    for p in &lay.legend {
        let mid = p.y + 0.5 * ROW_H * u - 2.0 * u;
        let sc = (p.x + 0.5 * SWATCH_W * u, mid);
        let text_x = p.x + SWATCH_W * u + 2.5 * u;
        let label = legend_label(&p.item);
        match p.item {
            LegendItem::State(st) => {
                robot_disc(pm, sc, (3.0 * u, 3.0 * u), st, None);
            }
            LegendItem::Head => {
                robot_disc(pm, (sc.0, sc.1 + 1.5 * u), (2.2 * u, 2.2 * u), 1, None);
                head_marker(pm, sc.0, sc.1 - 1.2 * u, 2.4 * u);
            }
            LegendItem::Impatience => {
                robot_disc(pm, sc, (2.2 * u, 2.2 * u), 3, None);
                impatience_ring(pm, sc, 2.2 * u, Some((0.6, 1.0)), None);
            }
            LegendItem::Link => {
                let (a, b) = ((sc.0 - 2.8 * u, sc.1), (sc.0 + 2.8 * u, sc.1));
                stroke(pm, line_path(a, b), &Pen::new(LINK, 1.6 * u), None);
                robot_disc(pm, a, (1.7 * u, 1.7 * u), 4, None);
                robot_disc(pm, b, (1.7 * u, 1.7 * u), 4, None);
                stroke(pm, line_path(a, b), &Pen::new(LINK, 0.5 * u), None);
            }
            LegendItem::Checkpoint(v) => checkpoint_mark(pm, sc.0, sc.1, 2.5 * u, v, None),
            LegendItem::Wall(k) => fill_box(
                pm,
                [
                    p.x + 1.5 * u,
                    mid - 2.5 * u,
                    p.x + (SWATCH_W - 1.5) * u,
                    mid + 2.5 * u,
                ],
                wall_colour(k),
                255,
                None,
            ),
            LegendItem::WallCell => fill_box(
                pm,
                [
                    p.x + 1.5 * u,
                    mid - 2.5 * u,
                    p.x + (SWATCH_W - 1.5) * u,
                    mid + 2.5 * u,
                ],
                HEAT_WALL,
                255,
                None,
            ),
            LegendItem::Cleared => stroke(
                pm,
                line_path((sc.0, mid - 4.5 * u), (sc.0, mid + 4.5 * u)),
                &Pen {
                    dash: Some((2.5 * u, 1.5 * u)),
                    ..Pen::new(OUTLINE, (0.7 * u).max(1.5))
                },
                None,
            ),
            LegendItem::ColourBar(full) => {
                draw_text(pm, &label, p.x, mid - 3.5 * u, s, TEXT);
                let bx = p.x + text_width(&label, s) + 3.0 * u;
                draw_colour_bar(pm, (bx, mid), u, s, full);
                continue;
            }
            LegendItem::Break => continue,
        }
        draw_text(pm, &label, text_x, mid - 3.5 * u, s, TEXT);
    }
}

/// A ramp with three value labels under it; the last carries "+" because larger
/// values saturate at the end colour.
fn draw_colour_bar(pm: &mut Pixmap, at: (f32, f32), u: f32, s: u32, full: f32) {
    let (bx, mid) = at;
    let bw = BAR_W * u;
    let bh = 4.0 * u;
    let bt = mid - 0.5 * bh;
    let n = bw.round().max(1.0) as usize;
    for k in 0..n {
        let t = (k as f32 + 0.5) / n as f32;
        fill_box(
            pm,
            [bx + k as f32, bt, bx + k as f32 + 1.0, bt + bh],
            pheromone_colour(t),
            255,
            None,
        );
    }
    let frame = Rect::from_ltrb(bx - 0.5, bt - 0.5, bx + bw + 0.5, bt + bh + 0.5);
    stroke(
        pm,
        frame.map(PathBuilder::from_rect),
        &Pen::new(FRAME, 1.0),
        None,
    );
    let full = if full.is_finite() && full > 0.0 {
        full
    } else {
        1.0
    };
    for (f, suffix) in [(0.0, ""), (0.5, ""), (1.0, "+")] {
        let v = f * full;
        let mut label = if full >= 10.0 {
            format!("{v:.0}")
        } else {
            format!("{v:.2}")
        };
        label.push_str(suffix);
        let tw = text_width(&label, s);
        let px = bx + f * bw;
        // End labels align inward so they stay under the bar and clear of its caption.
        let lx = if f == 0.0 {
            px
        } else if f == 1.0 {
            px - tw + text_width("+", s)
        } else {
            px - tw / 2.0
        };
        stroke(
            pm,
            line_path((px, bt + bh), (px, bt + bh + 1.5 * u)),
            &Pen::new(FRAME, 1.0),
            None,
        );
        draw_text(pm, &label, lx, bt + bh + 2.0 * u, s, TEXT);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(x: f32, y: f32, state: u8) -> RobotMark {
        RobotMark {
            x,
            y,
            z: 0.035,
            heading: 0.0,
            radius: 0.035,
            state,
            impatience: None,
            head: false,
            linked_to: None,
        }
    }

    fn rgb(pm: &Pixmap, x: f32, y: f32) -> [u8; 3] {
        let p = pm.pixel(x as u32, y as u32).expect("pixel inside image");
        [p.red(), p.green(), p.blue()]
    }

    fn close(a: [u8; 3], b: [u8; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= 3)
    }

    fn busy_scene() -> SnapshotScene {
        let mut sc = SnapshotScene::new("corridor  seed 1  t = 78.0 s", 24.0, 1.0);
        sc.walls.push(WallBox {
            x_min: 3.0,
            x_max: 3.1,
            y_min: 0.0,
            y_max: 1.0,
            height: 0.04,
            bottom: 0.0,
            kind: WallKind::Low,
        });
        sc.walls.push(WallBox {
            x_min: 6.0,
            x_max: 6.1,
            y_min: 0.0,
            y_max: 0.4,
            height: 0.3,
            bottom: 0.0,
            kind: WallKind::High,
        });
        for i in 0..6 {
            let mut r = robot(1.0 + 0.07 * i as f32, 0.5, 1);
            r.linked_to = if i > 0 { Some(i - 1) } else { None };
            r.head = i == 0;
            r.impatience = Some((3.0, 10.0));
            sc.robots.push(r);
        }
        sc.checkpoints.push((4.0, 0.5, true));
        sc.cleared_x = Some(22.0);
        sc
    }

    #[test]
    fn renders_a_valid_png_of_the_requested_width() {
        let png = render_png(&busy_scene(), 1200).expect("renders");
        let img = Pixmap::decode_png(&png).expect("decodes");
        assert_eq!(img.width(), 1200);
        assert!(img.height() > 150);
    }

    #[test]
    fn robot_pixel_has_its_state_colour_in_both_views() {
        let mut sc = SnapshotScene::new("t", 8.0, 1.0);
        sc.view_x = (0.0, 4.0);
        sc.robots.push(robot(2.0, 0.5, 2));
        let lay = Layout::new(&sc, 1600).expect("layout");
        let pm = render_pixmap(&sc, 1600).expect("renders");
        let (x, y) = lay.top_px(2.0, 0.5);
        assert!(
            close(rgb(&pm, x, y), state_colour(2)),
            "{:?}",
            rgb(&pm, x, y)
        );
        let (x, y) = lay.side_px(2.0, 0.035);
        assert!(
            close(rgb(&pm, x, y), state_colour(2)),
            "{:?}",
            rgb(&pm, x, y)
        );
    }

    #[test]
    fn hot_cell_differs_from_empty_cell() {
        let mut sc = SnapshotScene::new("heat", 2.0, 1.0);
        let (nx, ny) = (20, 10);
        let mut values = vec![0.0; nx * ny];
        values[5 * nx + 4] = 900.0;
        sc.pheromone = Some(HeatMap {
            nx,
            ny,
            cell: 0.1,
            origin_x: 0.0,
            origin_y: 0.0,
            values,
            wall: vec![false; nx * ny],
            full_scale: 1000.0,
        });
        let lay = Layout::new(&sc, 800).expect("layout");
        let pm = render_pixmap(&sc, 800).expect("renders");
        let (hx, hy) = lay.top_px(0.45, 0.55);
        let (ex, ey) = lay.top_px(1.45, 0.55);
        let (hot, empty) = (rgb(&pm, hx, hy), rgb(&pm, ex, ey));
        assert_ne!(hot, empty);
        assert!(close(empty, FLOOR));
        assert!(close(hot, pheromone_colour(0.9)));
    }

    #[test]
    fn degenerate_inputs_never_panic() {
        let empty = SnapshotScene::new("", 24.0, 1.0);
        assert!(render_png(&empty, 640).is_ok());
        assert!(matches!(render_png(&empty, 0), Err(RenderError::Size(..))));
        assert!(render_png(&empty, 10).is_err());
        assert!(render_png(&empty, u32::MAX).is_err());

        for view in [
            (5.0, 5.0),
            (6.0, 2.0),
            (f32::NAN, 3.0),
            (0.0, f32::INFINITY),
            (0.0, 1e-30),
        ] {
            let mut sc = empty.clone();
            sc.view_x = view;
            assert!(render_png(&sc, 800).is_err(), "{view:?}");
        }
        let mut sc = empty.clone();
        sc.arena_width = f32::NAN;
        assert!(render_png(&sc, 800).is_err());

        let mut sc = busy_scene();
        let mut bad = robot(f32::NAN, f32::INFINITY, 9);
        bad.z = f32::NAN;
        bad.heading = f32::NAN;
        bad.radius = f32::NAN;
        bad.impatience = Some((f32::NAN, 0.0));
        bad.linked_to = Some(999);
        bad.head = true;
        sc.robots.push(bad);
        let mut selfish = robot(2.0, 0.5, 4);
        selfish.linked_to = Some(sc.robots.len());
        selfish.impatience = Some((50.0, 1.0));
        selfish.radius = -1.0;
        sc.robots.push(selfish);
        sc.walls.push(WallBox {
            x_min: f32::NAN,
            x_max: 1.0,
            y_min: 0.0,
            y_max: f32::INFINITY,
            height: f32::NAN,
            bottom: 0.0,
            kind: WallKind::Side,
        });
        sc.checkpoints.push((f32::NAN, 0.5, false));
        sc.cleared_x = Some(f32::NAN);
        sc.pheromone = Some(HeatMap {
            nx: usize::MAX,
            ny: 2,
            cell: 0.07,
            origin_x: 0.0,
            origin_y: 0.0,
            values: vec![1.0; 4],
            wall: vec![],
            full_scale: 0.0,
        });
        assert!(render_png(&sc, 900).is_ok());

        // Absurdly large but finite values must be clipped, not overflow anything.
        let mut far = robot(1e30, -1e30, 4);
        far.z = 1e30;
        far.radius = 1e30;
        far.head = true;
        far.impatience = Some((1e30, 1e-30));
        sc.robots.push(far);
        sc.walls.push(WallBox {
            x_min: -1e30,
            x_max: 1e30,
            y_min: 0.2,
            y_max: 0.3,
            height: 1e30,
            bottom: 0.0,
            kind: WallKind::High,
        });
        sc.checkpoints.push((1e30, 1e30, true));
        assert!(render_png(&sc, 900).is_ok());
        let mut wide = empty.clone();
        wide.arena_width = 1e6;
        assert!(matches!(render_png(&wide, 900), Err(RenderError::Size(..))));
        for w in 1..64 {
            let _ = render_png(&empty, w);
        }
        sc.pheromone = Some(HeatMap {
            nx: 2,
            ny: 2,
            cell: f32::NAN,
            origin_x: 0.0,
            origin_y: 0.0,
            values: vec![f32::NAN, -1.0, f32::INFINITY, 5.0],
            wall: vec![true],
            full_scale: f32::NAN,
        });
        assert!(render_png(&sc, 900).is_ok());
        if let Some(h) = sc.pheromone.as_mut() {
            h.cell = 0.5;
        }
        assert!(render_png(&sc, 900).is_ok());
    }

    #[test]
    fn state_colours_are_distinct() {
        for a in 0..5u8 {
            for b in (a + 1)..5 {
                assert_ne!(state_colour(a), state_colour(b));
            }
        }
    }
}
