//! PNG versions of the report's figures, for slides and papers (`aerofdi evaluate --png`, cargo
//! feature `png`): the report's own SVG rasterised by resvg, with the Noto Sans font embedded in
//! the binary (crate `ttf-noto-sans`), so no system font is needed and the same SVG gives the
//! same PNG bytes on every machine.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use resvg::{tiny_skia, usvg};

use crate::error::{Error, FigureErrorKind, Result};

/// Pixels per SVG unit: a 640 × 400 figure becomes 1280 × 800 pixels.
pub const SCALE: f32 = 2.0;

/// The family name of the embedded font, used for every generic family of the SVG.
const FAMILY: &str = "Noto Sans";

/// The font database: only the embedded font, loaded once.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = usvg::fontdb::Database::new();
            db.load_font_data(ttf_noto_sans::REGULAR.to_vec());
            db.set_sans_serif_family(FAMILY);
            db.set_serif_family(FAMILY);
            db.set_monospace_family(FAMILY);
            Arc::new(db)
        })
        .clone()
}

/// Rasterises one SVG figure (white background) into PNG bytes; `name` is used in errors.
pub fn svg_to_png(svg: &str, name: &str) -> Result<Vec<u8>> {
    let err = |kind: FigureErrorKind| Error::Figure {
        path: PathBuf::from(name),
        kind,
    };
    let options = usvg::Options {
        font_family: FAMILY.to_string(),
        fontdb: fonts(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| {
        err(FigureErrorKind::SvgUnreadable {
            message: e.to_string(),
        })
    })?;
    let size = tree.size();
    let (width, height) = (
        (size.width() * SCALE).ceil() as u32,
        (size.height() * SCALE).ceil() as u32,
    );
    let mut pixmap = tiny_skia::Pixmap::new(width, height)
        .ok_or_else(|| err(FigureErrorKind::NoPixmap { width, height }))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(SCALE, SCALE),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().map_err(|e| {
        err(FigureErrorKind::PngEncoding {
            message: e.to_string(),
        })
    })
}

/// Writes `figures` (`(file name, SVG)`) as PNG files into `dir/png/`; returns their paths.
pub fn write_pngs(figures: &[(String, String)], dir: &Path) -> Result<Vec<PathBuf>> {
    let png_dir = dir.join("png");
    std::fs::create_dir_all(&png_dir).map_err(|e| Error::io(&png_dir, e))?;
    let mut written = Vec::with_capacity(figures.len());
    for (name, svg) in figures {
        let path = png_dir.join(Path::new(name).with_extension("png"));
        let bytes = svg_to_png(svg, name)?;
        std::fs::write(&path, bytes).map_err(|e| Error::io(&path, e))?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A figure with a black square on the left half and text on the right.
    const SVG: &str = r##"<svg width="40" height="20" viewBox="0 0 40 20" xmlns="http://www.w3.org/2000/svg">
<rect x="0" y="0" width="20" height="20" fill="#000000"/>
<text x="22" y="15" font-family="sans-serif" font-size="12" fill="#000000">Ag</text>
</svg>"##;

    fn decode(png: &[u8]) -> tiny_skia::Pixmap {
        tiny_skia::Pixmap::decode_png(png).unwrap()
    }

    #[test]
    fn a_figure_is_rasterised_at_twice_its_size_with_its_text() {
        let png = svg_to_png(SVG, "t.svg").unwrap();
        let image = decode(&png);
        assert_eq!((image.width(), image.height()), (80, 40));
        let dark = |x0: u32, x1: u32| {
            (0..40)
                .flat_map(|y| (x0..x1).map(move |x| (x, y)))
                .filter(|&(x, y)| image.pixel(x, y).is_some_and(|p| p.red() < 128))
                .count()
        };
        // The square fills the left half exactly; the text (drawn with the embedded font, as
        // there is no other) darkens some but not all of the right half.
        assert_eq!(dark(0, 40), 40 * 40);
        let text = dark(44, 80);
        assert!(text > 20 && text < 36 * 40 / 2, "{text} dark text pixels");
    }

    #[test]
    fn the_same_svg_gives_the_same_png_bytes() {
        assert_eq!(
            svg_to_png(SVG, "a.svg").unwrap(),
            svg_to_png(SVG, "b.svg").unwrap()
        );
    }

    #[test]
    fn an_unreadable_svg_is_an_error_naming_the_figure() {
        let msg = svg_to_png("<svg", "fip-alpha.svg").unwrap_err().to_string();
        assert!(msg.contains("fip-alpha.svg"), "{msg}");
    }
}
