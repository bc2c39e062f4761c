//! The HTML side of the report: the one escape function every value goes through, images
//! embedded at the size they are shown (as data URIs, linking the full-resolution PNG), and
//! small builders for tables. Markup is written as literals; anything that comes
//! from a record, a file name or a figure is passed through [`esc`] (the builders do it).

use anyhow::{bail, Context, Result};
use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

/// Escape text for HTML element content and quoted attribute values alike.
pub fn esc(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A figure with `digits` decimals, or "—" when it is missing or not finite.
pub fn num(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.digits$}"),
        _ => "—".into(),
    }
}

/// How an image is reduced to the size it is shown at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reduce {
    /// Colour, AO, normal and depth images: each shown pixel the mean of its block.
    Mean,
    /// Images whose pixels are values (heat maps, difference and FLIP maps): each shown pixel the
    /// block's largest value, so a lone bad pixel stays on the page.
    Max,
}

/// An image as a page shows it: embedded at the size it is shown, linking the full-resolution
/// PNG.
pub struct Shown {
    /// The embedded image, a `data:` URI of a lossless PNG.
    pub uri: String,
    /// The full-resolution PNG, relative to the page (percent-encoded, not yet HTML-escaped).
    pub href: String,
    pub width: u32,
    pub height: u32,
}

/// `rel`, a PNG a record names inside its folder `dir`, as shown `width` pixels wide: an image
/// wider than that is reduced (`reduce`) and re-encoded losslessly, a narrower one embedded as it
/// is. `link` is the folder as the page reaches it (empty for a page inside the folder), so the
/// link stays right when the folder and page are moved together. Only plain relative paths are
/// followed: a record cannot make the page embed a file outside its folder.
pub fn shown_image(
    dir: &Path,
    link: &Path,
    rel: &str,
    reduce: Reduce,
    width: u32,
) -> Result<Shown> {
    let inside = Path::new(rel)
        .components()
        .all(|c| matches!(c, Component::Normal(_)));
    if !inside || rel.is_empty() {
        bail!(
            "{}: the record names the image `{rel}`, which is not a path inside the folder",
            dir.display()
        );
    }
    let path = dir.join(rel);
    if rel.rsplit('.').next() != Some("png") {
        bail!("{}: not a PNG image", path.display());
    }
    let bytes = std::fs::read(&path)
        .with_context(|| format!("cannot read the image {} the record names", path.display()))?;
    let full = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .with_context(|| format!("{}: not a PNG image", path.display()))?
        .to_rgba8();
    let href = url_path(&link.join(rel));
    let (png, width, height) = if full.width() <= width {
        (bytes, full.width(), full.height())
    } else {
        let small = reduce_to(&full, width, reduce);
        let png = lossless_png(&small)
            .with_context(|| format!("{}: cannot encode its reduced copy", path.display()))?;
        (png, small.width(), small.height())
    };
    Ok(Shown {
        uri: format!("data:image/png;base64,{}", base64(&png)),
        href,
        width,
        height,
    })
}

/// `img` reduced to `width` pixels wide, the height in proportion (at least 1). The image is cut
/// into one block per shown pixel, block edges at the integer part of `i × full / shown`, so each
/// full-resolution pixel falls in exactly one block.
pub fn reduce_to(img: &image::RgbaImage, width: u32, reduce: Reduce) -> image::RgbaImage {
    let (fw, fh) = img.dimensions();
    let w = width.clamp(1, fw);
    let h = ((fh as u64 * w as u64 + fw as u64 / 2) / fw as u64).clamp(1, fh as u64) as u32;
    let edge = |i: u32, shown: u32, full: u32| (i as u64 * full as u64 / shown as u64) as u32;
    image::RgbaImage::from_fn(w, h, |x, y| {
        let (x0, x1) = (edge(x, w, fw), edge(x + 1, w, fw));
        let (y0, y1) = (edge(y, h, fh), edge(y + 1, h, fh));
        let block = (y0..y1).flat_map(|by| (x0..x1).map(move |bx| img.get_pixel(bx, by).0));
        image::Rgba(match reduce {
            Reduce::Mean => {
                let (mut sum, mut n) = ([0u64; 4], 0u64);
                for p in block {
                    for c in 0..4 {
                        sum[c] += p[c] as u64;
                    }
                    n += 1;
                }
                sum.map(|s| ((s + n / 2) / n) as u8)
            }
            Reduce::Max => block
                .max_by_key(|p| value_rank(*p))
                .expect("a block has a pixel"),
        })
    })
}

/// The order of a value image's pixels by the value they show. The colour ramps of portloss's
/// value images (the difference heat map, black → red → yellow → white, and nv-flip's magma)
/// both grow in channel sum with the value; the difference map's mark of a non-finite value
/// (magenta, off the ramp) outranks every value.
fn value_rank(p: [u8; 4]) -> u32 {
    if p == crate::measure::image_diff::NONFINITE_COLOUR {
        u32::MAX
    } else {
        p[0] as u32 + p[1] as u32 + p[2] as u32
    }
}

/// `img` as PNG bytes, in the smallest of grey, RGB and RGBA that holds it exactly.
fn lossless_png(img: &image::RgbaImage) -> Result<Vec<u8>> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::{ExtendedColorType, ImageEncoder};
    let px = || img.pixels().map(|p| p.0);
    let opaque = px().all(|p| p[3] == 255);
    let grey = opaque && px().all(|p| p[0] == p[1] && p[1] == p[2]);
    let (data, colour): (Vec<u8>, _) = if grey {
        (px().map(|p| p[0]).collect(), ExtendedColorType::L8)
    } else if opaque {
        (
            px().flat_map(|p| [p[0], p[1], p[2]]).collect(),
            ExtendedColorType::Rgb8,
        )
    } else {
        (img.as_raw().clone(), ExtendedColorType::Rgba8)
    };
    let mut out = Vec::new();
    PngEncoder::new_with_quality(&mut out, CompressionType::Best, FilterType::Adaptive)
        .write_image(&data, img.width(), img.height(), colour)?;
    Ok(out)
}

/// A relative path as a URL path: `/` between its parts, every byte but the unreserved ones
/// (RFC 3986) percent-encoded.
fn url_path(path: &Path) -> String {
    let mut out = String::new();
    for (i, part) in path.components().enumerate() {
        if i > 0 {
            out.push('/');
        }
        match part {
            Component::ParentDir => out.push_str(".."),
            Component::CurDir => out.push('.'),
            c => {
                for b in c.as_os_str().to_string_lossy().bytes() {
                    if b.is_ascii_alphanumeric() || b"-._~".contains(&b) {
                        out.push(b as char);
                    } else {
                        let _ = write!(out, "%{b:02X}");
                    }
                }
            }
        }
    }
    out
}

/// The path that leads from the folder `from` to `to`, both as they are on disk (resolved).
pub fn relative_path(from: &Path, to: &Path) -> Result<PathBuf> {
    let resolve = |p: &Path| {
        p.canonicalize()
            .with_context(|| format!("cannot resolve {}", p.display()))
    };
    let (from, to) = (resolve(from)?, resolve(to)?);
    let common = from
        .components()
        .zip(to.components())
        .take_while(|(a, b)| a == b)
        .count();
    let mut out = PathBuf::new();
    for _ in from.components().skip(common) {
        out.push("..");
    }
    for c in to.components().skip(common) {
        out.push(c);
    }
    Ok(out)
}

/// Standard base64 (RFC 4648 §4) with padding.
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A table: a header row and body rows of cells, every cell's text escaped. A cell may carry a
/// title (shown on hover) with the full text of a shortened value.
pub struct Table {
    class: &'static str,
    header: Vec<String>,
    rows: Vec<Vec<Cell>>,
}

pub struct Cell {
    pub text: String,
    pub title: Option<String>,
}

impl From<String> for Cell {
    fn from(text: String) -> Cell {
        Cell { text, title: None }
    }
}

impl From<&str> for Cell {
    fn from(text: &str) -> Cell {
        Cell::from(text.to_string())
    }
}

impl Table {
    pub fn new(class: &'static str, header: &[&str]) -> Table {
        Table {
            class,
            header: header.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    pub fn row(&mut self, cells: Vec<Cell>) {
        self.rows.push(cells);
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    pub fn html(&self) -> String {
        let mut s = format!("<table class=\"{}\">\n<thead><tr>", esc(self.class));
        for h in &self.header {
            let _ = write!(s, "<th>{}</th>", esc(h));
        }
        s.push_str("</tr></thead>\n<tbody>\n");
        for row in &self.rows {
            s.push_str("<tr>");
            for c in row {
                match &c.title {
                    Some(t) => {
                        let _ = write!(s, "<td title=\"{}\">{}</td>", esc(t), esc(&c.text));
                    }
                    None => {
                        let _ = write!(s, "<td>{}</td>", esc(&c.text));
                    }
                }
            }
            s.push_str("</tr>\n");
        }
        s.push_str("</tbody></table>\n");
        s
    }
}

/// A paragraph of escaped text.
pub fn para(text: &str) -> String {
    format!("<p>{}</p>\n", esc(text))
}

/// A bulleted list of escaped items.
pub fn list(items: &[String]) -> String {
    let mut s = String::from("<ul>\n");
    for i in items {
        let _ = writeln!(s, "<li>{}</li>", esc(i));
    }
    s.push_str("</ul>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markup_characters_are_escaped() {
        assert_eq!(
            esc("<script>alert('x' & \"y\")</script>"),
            "&lt;script&gt;alert(&#39;x&#39; &amp; &quot;y&quot;)&lt;/script&gt;"
        );
    }

    #[test]
    fn base64_matches_rfc_4648_test_vectors() {
        for (input, encoded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), encoded);
        }
    }

    #[test]
    fn an_image_outside_the_folder_or_not_a_png_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let shown = |rel: &str| {
            shown_image(dir.path(), Path::new(""), rel, Reduce::Mean, 360).map(|s| s.href)
        };
        for rel in ["../x.png", "/etc/x.png", ""] {
            let e = shown(rel).unwrap_err().to_string();
            assert!(e.contains("not a path inside the folder"), "{rel}: {e}");
        }
        let e = shown("gl4/final.png").unwrap_err();
        assert!(format!("{e:#}").contains("gl4/final.png"), "{e:#}");
        std::fs::write(dir.path().join("a.png"), b"not a png").unwrap();
        std::fs::write(dir.path().join("b.jpg"), b"\xff\xd8").unwrap();
        for rel in ["a.png", "b.jpg"] {
            let e = format!("{:#}", shown(rel).unwrap_err());
            assert!(e.contains("not a PNG image") && e.contains(rel), "{e}");
        }
    }

    fn grey(w: u32, h: u32, v: u8) -> image::RgbaImage {
        image::RgbaImage::from_pixel(w, h, image::Rgba([v, v, v, 255]))
    }

    #[test]
    fn the_maximum_keeps_a_lone_hot_pixel_and_the_mean_averages() {
        // 1920×1080 to 360 wide: blocks of 5 or 6 columns; one hot pixel anywhere survives.
        for (x, y) in [(0, 0), (1919, 1079), (1001, 537)] {
            let mut img = grey(1920, 1080, 0);
            img.put_pixel(x, y, image::Rgba([255, 60, 0, 255]));
            let small = reduce_to(&img, 360, Reduce::Max);
            assert_eq!(small.dimensions(), (360, 203));
            let hot: Vec<_> = small.pixels().filter(|p| p.0 != [0, 0, 0, 255]).collect();
            assert_eq!(hot, [&image::Rgba([255, 60, 0, 255])], "({x}, {y})");
        }
        // A block of one white pixel among black ones: its mean is the share of white.
        let mut img = grey(4, 2, 0);
        img.put_pixel(1, 0, image::Rgba([255, 255, 255, 255]));
        let small = reduce_to(&img, 2, Reduce::Mean);
        assert_eq!(small.dimensions(), (2, 1));
        assert_eq!(small.get_pixel(0, 0).0, [64, 64, 64, 255]);
        assert_eq!(small.get_pixel(1, 0).0, [0, 0, 0, 255]);
        let max = reduce_to(&img, 2, Reduce::Max);
        assert_eq!(max.get_pixel(0, 0).0, [255, 255, 255, 255]);
        // Every pixel of the image is in exactly one block: a uniform image stays uniform.
        let small = reduce_to(&grey(1000, 7, 90), 360, Reduce::Mean);
        assert_eq!(small.dimensions(), (360, 3));
        assert!(small.pixels().all(|p| p.0 == [90, 90, 90, 255]));
    }

    #[test]
    fn the_value_maps_ramps_rise_in_rank_and_a_non_finite_mark_outranks_them() {
        let ramp = |rgb: &[u8]| -> Vec<u32> {
            rgb.chunks_exact(3)
                .map(|p| value_rank([p[0], p[1], p[2], 255]))
                .collect()
        };
        let magma = ramp(&nv_flip::magma_lut().to_vec());
        assert_eq!(magma.len(), 256);
        assert!(magma.windows(2).all(|w| w[0] <= w[1]), "{magma:?}");
        // The difference heat map over a sweep of differences, an infinite one at the end.
        use crate::measure::image_diff::{heat_map, Image};
        let n = 64;
        let image = |rgba: Vec<f32>| Image {
            width: n,
            height: 1,
            rgba,
        };
        let a = image(vec![0.0; (n * 4) as usize]);
        let mut b: Vec<f32> = (0..n)
            .flat_map(|i| [i as f32 / 40.0, 0.0, 0.0, 1.0])
            .collect();
        b[(n as usize - 1) * 4] = f32::INFINITY;
        let heat = heat_map(&a, &image(b), 1.0);
        let rgb: Vec<u8> = heat
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        let ranks = ramp(&rgb);
        assert!(ranks.windows(2).all(|w| w[0] <= w[1]), "{ranks:?}");
        assert_eq!(*ranks.last().unwrap(), u32::MAX);
        assert!(ranks[ranks.len() - 2] < u32::MAX);
    }

    #[test]
    fn a_wide_image_is_embedded_reduced_and_lossless_a_narrow_one_as_it_is() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("gl4")).unwrap();
        let mut wide = grey(1000, 500, 10);
        wide.put_pixel(3, 3, image::Rgba([200, 20, 20, 255]));
        wide.save(dir.path().join("gl4/wide.png")).unwrap();
        grey(100, 50, 7)
            .save(dir.path().join("gl4/narrow.png"))
            .unwrap();
        let link = Path::new("../the run");
        let s = shown_image(dir.path(), link, "gl4/wide.png", Reduce::Max, 360).unwrap();
        assert_eq!(s.href, "../the%20run/gl4/wide.png");
        assert_eq!((s.width, s.height), (360, 180));
        let small = reduce_to(&wide, 360, Reduce::Max);
        let png = lossless_png(&small).unwrap();
        assert_eq!(s.uri, format!("data:image/png;base64,{}", base64(&png)));
        // Lossless, in the fewest channels that hold it (RGB here: opaque, not grey).
        let back = image::load_from_memory(&png).unwrap();
        assert_eq!(back.color(), image::ColorType::Rgb8);
        assert_eq!(back.to_rgba8(), small);
        let grey_png = lossless_png(&grey(4, 4, 3)).unwrap();
        assert_eq!(
            image::load_from_memory(&grey_png).unwrap().color(),
            image::ColorType::L8
        );
        let s = shown_image(
            dir.path(),
            Path::new(""),
            "gl4/narrow.png",
            Reduce::Mean,
            360,
        )
        .unwrap();
        assert_eq!(
            (s.href.as_str(), s.width, s.height),
            ("gl4/narrow.png", 100, 50)
        );
        let file = std::fs::read(dir.path().join("gl4/narrow.png")).unwrap();
        assert_eq!(s.uri, format!("data:image/png;base64,{}", base64(&file)));
    }

    #[test]
    fn a_relative_path_leads_from_one_folder_to_another() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a/page"), dir.path().join("b/run"));
        std::fs::create_dir_all(&a).unwrap();
        std::fs::create_dir_all(&b).unwrap();
        assert_eq!(relative_path(&a, &b).unwrap(), Path::new("../../b/run"));
        assert_eq!(relative_path(&b, &b).unwrap(), Path::new(""));
        assert_eq!(relative_path(dir.path(), &b).unwrap(), Path::new("b/run"));
    }
}
