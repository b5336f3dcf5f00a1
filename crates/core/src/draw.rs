//! Drawing on [`Rgb8`] images: the toolkit every picture of modnav (navmesh, maps, view points,
//! episodes) is drawn with, so that marks, colours and scale bars look the same everywhere.
//! Coordinates are pixels, `(0, 0)` top-left; everything is clipped to the image.

use crate::image::Rgb8;

/// Sets one pixel (ignored outside the image).
pub fn put(img: &mut Rgb8, x: i64, y: i64, rgb: [u8; 3]) {
    if x >= 0 && y >= 0 {
        if let Some(p) = img.get_mut(x as u32, y as u32) {
            *p = rgb;
        }
    }
}

/// Fills the rectangle `[x0, x1) × [y0, y1)`.
pub fn fill_rect(img: &mut Rgb8, x0: i64, y0: i64, x1: i64, y1: i64, rgb: [u8; 3]) {
    let (x0, y0) = (x0.max(0), y0.max(0));
    let (x1, y1) = (x1.min(img.width as i64), y1.min(img.height as i64));
    for y in y0..y1 {
        for x in x0..x1 {
            put(img, x, y, rgb);
        }
    }
}

/// A filled disc of radius `r` pixels centred on `(cx, cy)`.
pub fn disc(img: &mut Rgb8, cx: i64, cy: i64, r: i64, rgb: [u8; 3]) {
    for dy in -r..=r {
        for dx in -r..=r {
            if dx * dx + dy * dy <= r * r {
                put(img, cx + dx, cy + dy, rgb);
            }
        }
    }
}

/// A line from `a` to `b`, `width` pixels wide (square pen).
pub fn line(img: &mut Rgb8, a: (f32, f32), b: (f32, f32), width: u32, rgb: [u8; 3]) {
    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
    let h = width as i64 / 2;
    for i in 0..=n {
        let t = i as f32 / n as f32;
        let (x, y) = ((a.0 + (b.0 - a.0) * t).round() as i64, (a.1 + (b.1 - a.1) * t).round() as i64);
        fill_rect(img, x - h, y - h, x - h + width.max(1) as i64, y - h + width.max(1) as i64, rgb);
    }
}

/// A horizontal scale bar `len` pixels long with end ticks, its left end at `(x, y)`.
pub fn scale_bar(img: &mut Rgb8, x: i64, y: i64, len: i64, rgb: [u8; 3]) {
    fill_rect(img, x, y - 1, x + len + 1, y + 2, rgb);
    for e in [x, x + len] {
        fill_rect(img, e, y - 5, e + 1, y + 6, rgb);
    }
}

/// Pixels per glyph cell of [`text`] at scale 1 (the 8×8 font).
pub const GLYPH: i64 = 8;

/// The width in pixels of `s` drawn by [`text`] at `scale`.
pub fn text_width(s: &str, scale: u32) -> i64 {
    s.chars().count() as i64 * GLYPH * scale.max(1) as i64
}

/// Writes `s` with its top-left corner at `(x, y)` in the public-domain 8×8 font (`font8x8`),
/// `scale` pixels per font pixel; characters outside printable ASCII are drawn as `?`. Returns the
/// x just after the last glyph.
pub fn text(img: &mut Rgb8, x: i64, y: i64, s: &str, scale: u32, rgb: [u8; 3]) -> i64 {
    let k = scale.max(1) as i64;
    let mut cx = x;
    for ch in s.chars() {
        let code = if (' '..='~').contains(&ch) { ch as usize } else { '?' as usize };
        let rows = font8x8::legacy::BASIC_LEGACY[code];
        for (r, bits) in rows.iter().enumerate() {
            for c in 0..8 {
                if bits >> c & 1 == 1 {
                    let (px, py) = (cx + c * k, y + r as i64 * k);
                    fill_rect(img, px, py, px + k, py + k, rgb);
                }
            }
        }
        cx += GLYPH * k;
    }
    cx
}

/// A heat colour for `t ∈ [0, 1]` (dark blue → cyan → yellow → red).
pub fn heat(t: f32) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0);
    let stops = [[20.0, 30.0, 110.0], [30.0, 170.0, 200.0], [240.0, 220.0, 60.0], [200.0, 30.0, 30.0]];
    let s = t * 3.0;
    let i = (s.floor() as usize).min(2);
    let f = s - i as f32;
    [0, 1, 2].map(|k| (stops[i][k] + (stops[i + 1][k] - stops[i][k]) * f) as u8)
}

/// A distinct colour for class or id `i` (12 colours, repeating).
pub fn palette(i: usize) -> [u8; 3] {
    const P: [[u8; 3]; 12] = [
        [230, 25, 75],
        [60, 180, 75],
        [255, 225, 25],
        [0, 130, 200],
        [245, 130, 48],
        [145, 30, 180],
        [70, 240, 240],
        [240, 50, 230],
        [210, 245, 60],
        [250, 190, 212],
        [0, 128, 128],
        [170, 110, 40],
    ];
    P[i % P.len()]
}

/// The colour of a semantic id: black for 0 (the stage / nothing), else [`palette`]`(id − 1)`.
pub fn id_colour(id: u32) -> [u8; 3] {
    if id == 0 {
        [0, 0, 0]
    } else {
        palette(id as usize - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_land_on_the_pixels_they_name_and_clip() {
        let mut img = Rgb8::filled(20, 10, [255, 255, 255]);
        fill_rect(&mut img, -5, -5, 2, 2, [1, 1, 1]);
        assert_eq!((img.get(1, 1), img.get(2, 1)), (Some(&[1, 1, 1]), Some(&[255, 255, 255])));
        disc(&mut img, 10, 5, 2, [2, 2, 2]);
        assert_eq!((img.get(12, 5), img.get(12, 7)), (Some(&[2, 2, 2]), Some(&[255, 255, 255])));
        line(&mut img, (0.0, 9.0), (19.0, 9.0), 1, [3, 3, 3]);
        assert!(img.row(9).iter().all(|p| *p == [3, 3, 3]));
        assert_eq!((heat(0.0), heat(1.0)), ([20, 30, 110], [200, 30, 30]));
        assert_eq!((id_colour(0), id_colour(1)), ([0, 0, 0], palette(0)));
    }

    #[test]
    fn text_draws_the_font_glyphs_at_their_cells() {
        // 'I' in the 8×8 font: row 0 is 0x1E (columns 1–4 set), row 7 is empty.
        let mut img = Rgb8::filled(40, 20, [0, 0, 0]);
        let end = text(&mut img, 2, 3, "I?", 2, [9, 9, 9]);
        assert_eq!(end, 2 + 2 * 16);
        assert_eq!(text_width("I?", 2), 32);
        let on = |x: i64, y: i64| img.get(x as u32, y as u32) == Some(&[9, 9, 9]);
        assert!(!on(2, 3) && on(2 + 2, 3) && on(2 + 9, 4) && !on(2 + 10, 3));
        assert!((0..16).all(|x| !on(2 + x, 3 + 14)), "row 7 of 'I' is empty");
        // A non-ASCII character is drawn like '?'.
        let mut a = Rgb8::filled(8, 8, [0, 0, 0]);
        let mut b = a.clone();
        text(&mut a, 0, 0, "é", 1, [1, 1, 1]);
        text(&mut b, 0, 0, "?", 1, [1, 1, 1]);
        assert_eq!(a, b);
    }
}
