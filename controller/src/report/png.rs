//! PNG copies of the SVG figures, rasterised with resvg (pure Rust) and the system fonts,
//! for viewers that do not show SVG.

use anyhow::{Context, Result};
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// The system fonts, with the files of the figures' families read into memory once: a face
/// whose source is a file is read again for every glyph drawn (the outline, then the colour,
/// bitmap and SVG tables), which took a tenth of a short `agv run`.
fn fonts() -> Arc<resvg::usvg::fontdb::Database> {
    use resvg::usvg::fontdb::{Database, Source};
    static DB: OnceLock<Arc<Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut system = Database::new();
        system.load_system_fonts();
        let wanted = |f: &resvg::usvg::fontdb::FaceInfo| {
            f.families.iter().any(|(name, _)| super::svg::FONT_FAMILIES.contains(&name.as_str()))
        };
        let mut files: Vec<std::path::PathBuf> = system
            .faces()
            .filter(|f| wanted(f))
            .filter_map(|f| match &f.source {
                Source::File(p) => Some(p.clone()),
                _ => None,
            })
            .collect();
        files.sort();
        files.dedup();
        let mut db = Database::new();
        let mut loaded = Vec::new();
        for p in files {
            if let Ok(bytes) = std::fs::read(&p) {
                db.load_font_data(bytes);
                loaded.push(p);
            }
        }
        for f in system.faces() {
            if !matches!(&f.source, Source::File(p) if loaded.contains(p)) {
                db.push_face_info(f.clone());
            }
        }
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
