//! PNG copies of the SVG figures, rasterised with resvg (pure Rust) and the system fonts,
//! for viewers that do not show SVG.

use anyhow::{Context, Result};
use std::path::Path;
use std::sync::{Arc, OnceLock};

fn fonts() -> Arc<resvg::usvg::fontdb::Database> {
    static DB: OnceLock<Arc<resvg::usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = resvg::usvg::fontdb::Database::new();
        db.load_system_fonts();
        Arc::new(db)
    })
    .clone()
}

/// Rasterise `svg` at `scale` (1 = one pixel per SVG unit) into PNG bytes.
pub fn svg_to_png(svg: &str, scale: f32) -> Result<Vec<u8>> {
    let opt = resvg::usvg::Options { fontdb: fonts(), ..Default::default() };
    let tree = resvg::usvg::Tree::from_str(svg, &opt).context("invalid SVG")?;
    let size = tree.size();
    let (w, h) = ((size.width() * scale).ceil() as u32, (size.height() * scale).ceil() as u32);
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w.max(1), h.max(1)).context("the image is too large")?;
    resvg::render(&tree, resvg::tiny_skia::Transform::from_scale(scale, scale), &mut pixmap.as_mut());
    pixmap.encode_png().context("PNG encoding failed")
}

/// Write `svg` as a PNG file next to it.
pub fn write_png(svg: &str, path: &Path) -> Result<()> {
    let bytes = svg_to_png(svg, 1.0)?;
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn rasterises_a_figure() {
        let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><rect width="40" height="20" fill="#f00"/><text x="2" y="15" font-size="12">ok</text></svg>"##;
        let png = super::svg_to_png(svg, 1.0).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(super::svg_to_png("not svg", 1.0).is_err());
    }
}
