//! Labels for snapshots and charts, in DejaVu Sans rasterised by ab_glyph.
//!
//! The font is embedded in the binary (`assets/DejaVuSans.ttf`, with its licence
//! beside it), so figures look the same on every machine and need no system fonts.
//! Sizes are given as a scale `s`: capitals stand `7 * s` pixels tall, the height of
//! the 5-by-7 bitmap font these functions replaced, so layouts kept their spacing.

use std::sync::LazyLock;

use ab_glyph::{Font, FontRef, GlyphId, PxScale, ScaleFont, point};
use tiny_skia::{Pixmap, PremultipliedColorU8};

/// DejaVu Sans, for plotters as well.
pub(super) const FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

static FONT: LazyLock<Face> = LazyLock::new(|| {
    let font =
        FontRef::try_from_slice(FONT_BYTES).expect("the embedded DejaVu Sans is a valid font");
    let cap = font
        .outline(font.glyph_id('H'))
        .map_or(0.73 * font.height_unscaled(), |o| o.bounds.height().abs());
    Face {
        height_per_cap: font.height_unscaled() / cap,
        font,
    }
});

struct Face {
    font: FontRef<'static>,
    /// The font's line height over its capitals' height, to turn a cap height into
    /// ab_glyph's pixel scale.
    height_per_cap: f32,
}

fn scale(s: u32) -> PxScale {
    PxScale::from(7.0 * s as f32 * FONT.height_per_cap)
}

/// The pen position of each glyph of `text` from its start, pixels, and the width of
/// the whole run: advances plus kerning.
fn layout(text: &str, s: u32) -> (Vec<(GlyphId, f32)>, f32) {
    let font = FONT.font.as_scaled(scale(s));
    let mut placed = Vec::with_capacity(text.len());
    let mut caret = 0.0;
    let mut previous: Option<GlyphId> = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = previous {
            caret += font.kern(p, id);
        }
        placed.push((id, caret));
        caret += font.h_advance(id);
        previous = Some(id);
    }
    (placed, caret)
}

/// The width `text` takes at scale `s`, pixels.
pub(super) fn text_width(text: &str, s: u32) -> f32 {
    layout(text, s).1
}

/// Draws `text` with the top-left of its capitals at (x, y), anti-aliased over what
/// is already there. Descenders reach about `2 * s` below the capitals.
pub(super) fn draw_text(pm: &mut Pixmap, text: &str, x: f32, y: f32, s: u32, c: [u8; 3]) {
    if !(x.is_finite() && y.is_finite()) {
        return;
    }
    let scale = scale(s);
    let baseline = y.round() + 7.0 * s as f32;
    let (width, height) = (pm.width() as i64, pm.height() as i64);
    let pixels = pm.pixels_mut();
    for (id, dx) in layout(text, s).0 {
        let glyph = id.with_scale_and_position(scale, point(x.round() + dx, baseline));
        let Some(outline) = FONT.font.outline_glyph(glyph) else {
            continue; // a space, or a character the font lacks
        };
        let origin = outline.px_bounds().min;
        outline.draw(|gx, gy, coverage| {
            let (px, py) = (origin.x as i64 + gx as i64, origin.y as i64 + gy as i64);
            if (0..width).contains(&px) && (0..height).contains(&py) {
                let i = (py * width + px) as usize;
                pixels[i] = blend(pixels[i], c, coverage);
            }
        });
    }
}

/// `c` at `coverage` over `under`, in premultiplied alpha.
fn blend(under: PremultipliedColorU8, c: [u8; 3], coverage: f32) -> PremultipliedColorU8 {
    let a = coverage.clamp(0.0, 1.0);
    let mix = |top: f32, below: u8| (top * a + below as f32 * (1.0 - a)).round() as u8;
    let alpha = mix(255.0, under.alpha());
    let channel = |top: u8, below: u8| mix(top as f32, below).min(alpha);
    PremultipliedColorU8::from_rgba(
        channel(c[0], under.red()),
        channel(c[1], under.green()),
        channel(c[2], under.blue()),
        alpha,
    )
    .unwrap_or(under)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_has_every_character_the_figures_use() {
        let used =
            "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 .,:;-+=()[]/%x°±µ×";
        for c in used.chars() {
            assert!(
                c == ' ' || FONT.font.glyph_id(c).0 != 0,
                "DejaVu Sans lacks {c:?}"
            );
        }
    }

    #[test]
    fn text_is_drawn_inside_its_measured_box_and_nowhere_else() {
        let mut pm = Pixmap::new(200, 40).unwrap();
        pm.fill(tiny_skia::Color::WHITE);
        let (x, y, s) = (10.0, 10.0, 2);
        draw_text(&mut pm, "Snakebot 15", x, y, s, [0, 0, 0]);
        let w = text_width("Snakebot 15", s);
        assert!(w > 60.0 && w < 140.0, "width {w}");
        let mut inked = 0;
        for (i, p) in pm.pixels().iter().enumerate() {
            let (px, py) = ((i % 200) as f32, (i / 200) as f32);
            if p.red() < 128 {
                inked += 1;
                assert!(px >= x - 1.0 && px <= x + w + 1.0, "ink at x {px}");
                assert!(py >= y - 2.0 && py <= y + 9.0 * s as f32, "ink at y {py}");
            }
        }
        assert!(inked > 100, "only {inked} dark pixels");
    }

    #[test]
    fn text_off_the_pixmap_or_at_nan_is_skipped() {
        let mut pm = Pixmap::new(20, 20).unwrap();
        draw_text(&mut pm, "far away", 1e6, -1e6, 3, [0, 0, 0]);
        draw_text(&mut pm, "nan", f32::NAN, 0.0, 1, [0, 0, 0]);
        draw_text(&mut pm, "partly off", -15.0, 15.0, 2, [0, 0, 0]);
        assert!(pm.pixels().iter().all(|p| p.alpha() == 0 || p.red() == 0));
    }
}
