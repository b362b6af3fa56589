//! Pictures (`--plot`, `--render`) written as SVG or PNG, chosen by the file's extension.
//!
//! The drawing code (`plot`, `render`) makes SVG text only, so both formats show the same
//! picture: an SVG is written as it is, a PNG is that SVG rasterised by resvg at twice its
//! size. Labels need a font; resvg takes the system's (fontconfig), and where the system has
//! none the PNG is drawn without its text and the caller is told, so it can say so.

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::write_atomic;

/// The picture formats tetbound writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Picture {
    Svg,
    Png,
}

impl Picture {
    /// The format named by `path`'s extension (any case), if it is one tetbound writes.
    pub fn of(path: &Path) -> Option<Picture> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "svg" => Some(Picture::Svg),
            "png" => Some(Picture::Png),
            _ => None,
        }
    }
}

/// Pixels per SVG unit in a PNG: the SVGs are laid out at 960 units wide, and a PNG twice
/// that stays sharp on a high-density screen and in a slide.
const PNG_SCALE: f32 = 2.0;

/// Whether a written picture carries its text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Labels {
    /// Every label is drawn (always so for SVG, whose viewer supplies the font).
    Drawn,
    /// A PNG drawn without its labels: the system has no font (install e.g. Debian's
    /// fonts-dejavu-core).
    NoFont,
}

/// Writes `svg` to `path` as SVG or PNG by the path's extension (atomically, as every
/// output is). A name that is neither is a usage error.
pub fn write_picture(path: &Path, svg: &str) -> Result<Labels> {
    match Picture::of(path) {
        Some(Picture::Svg) => write_atomic(path, |w| w.write_all(svg.as_bytes())).map(|_| Labels::Drawn),
        Some(Picture::Png) => {
            let (png, labels) = rasterise(svg).map_err(|msg| Error::Usage(format!("{}: {msg}", path.display())))?;
            write_atomic(path, |w| w.write_all(&png))?;
            Ok(labels)
        }
        None => Err(Error::Usage(format!("{}: a picture is written as .svg or .png", path.display()))),
    }
}

/// The PNG bytes of `svg` at [`PNG_SCALE`], on its own (white) background.
fn rasterise(svg: &str) -> std::result::Result<(Vec<u8>, Labels), String> {
    use resvg::{tiny_skia, usvg};
    let mut fonts = usvg::fontdb::Database::new();
    fonts.load_system_fonts();
    let labels = if fonts.is_empty() { Labels::NoFont } else { Labels::Drawn };
    // the pictures ask for "sans-serif"; where fontconfig's choice for it is not installed,
    // an installed "Sans" family, or else any, beats no labels
    let sans = usvg::fontdb::Query { families: &[usvg::fontdb::Family::SansSerif], ..Default::default() };
    if fonts.query(&sans).is_none() {
        let families: Vec<String> = fonts.faces().filter_map(|f| f.families.first().map(|(n, _)| n.clone())).collect();
        let sans = |n: &&String| n.contains("Sans") && !n.contains("Mono");
        let installed = families.iter().find(sans).or(families.first()).cloned();
        if let Some(family) = installed {
            fonts.set_sans_serif_family(family);
        }
    }
    let resolver = usvg::FontdbResolver::new(move || fonts);
    let resolvers = usvg::Resolvers { font: &resolver, ..usvg::Resolvers::default() };
    let options = usvg::Options::default();
    let tree =
        usvg::Tree::from_str(svg, &options, &resolvers).map_err(|e| format!("the picture is not valid SVG: {e}"))?;
    let size = tree.size().scale_by(PNG_SCALE).ok_or("the picture has no size")?.to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).ok_or("the picture is too large for a PNG")?;
    resvg::render(&tree, tiny_skia::Transform::from_scale(PNG_SCALE, PNG_SCALE), &mut pixmap.as_mut());
    let png = pixmap.encode_png().map_err(|e| format!("PNG encoding failed: {e}"))?;
    Ok((png, labels))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_come_from_the_extension_in_any_case() {
        assert_eq!(Picture::of(Path::new("a/b.SVG")), Some(Picture::Svg));
        assert_eq!(Picture::of(Path::new("b.png")), Some(Picture::Png));
        assert_eq!(Picture::of(Path::new("b.jpg")), None);
        assert_eq!(Picture::of(Path::new("png")), None);
    }

    #[test]
    fn a_png_is_the_svg_at_twice_its_size_with_its_colours() {
        let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20" viewBox="0 0 40 20">
<rect width="40" height="20" fill="white"/><rect x="20" width="20" height="20" fill="#ff0000"/></svg>"##;
        let (png, _) = rasterise(svg).unwrap();
        // the PNG header: signature, then IHDR's width and height (big-endian)
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 80);
        assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 40);
        let pixmap = resvg::tiny_skia::Pixmap::decode_png(&png).unwrap();
        let left = pixmap.pixel(10, 20).unwrap();
        let right = pixmap.pixel(70, 20).unwrap();
        assert_eq!((left.red(), left.green(), left.blue()), (255, 255, 255));
        assert_eq!((right.red(), right.green(), right.blue()), (255, 0, 0));
    }

    #[test]
    fn invalid_svg_is_an_error_not_a_panic() {
        assert!(rasterise("<svg").is_err());
    }
}
