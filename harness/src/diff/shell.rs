//! The parts every HTML page of the harness shares (the instructor's diff report, the student's
//! page in [`crate::page`]): one self-contained file with inline CSS, images as `data:` PNGs,
//! and a Content-Security-Policy that lets no request leave the page and runs only the page's
//! own script, allowed by its SHA-256 hash.

use image::RgbaImage;
use sha2::{Digest, Sha256};
use std::fmt::Write;

/// HTML-escapes text for element content and quoted attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            // Control characters (a student's output may hold ESC) are not valid in HTML text.
            c if c.is_control() && c != '\n' && c != '\t' => {
                let _ = write!(out, "&#x{:X};", 0x2400 + (c as u32 & 0x1F));
            }
            c => out.push(c),
        }
    }
    out
}

/// The style both pages start from; each adds its own after it.
pub const BASE_STYLE: &str = "
body { font: 14px/1.45 system-ui, sans-serif; margin: 1.5em; color: #222; background: #fafafa; }
h1 { font-size: 1.4em; } h2 { font-size: 1.15em; margin-top: 1.6em; }
section { background: #fff; border: 1px solid #ddd; border-radius: 6px; padding: 0.8em 1.2em; margin: 1em 0; }
.pass { color: #176f2c; } .fail { color: #b00020; } .skipped, .other { color: #7a5b00; }
.pictures { display: flex; flex-wrap: wrap; gap: 1em; }
figure { margin: 0; } figcaption { font-size: 0.9em; color: #555; max-width: 260px; }
img { image-rendering: pixelated; border: 1px solid #ccc; background: repeating-conic-gradient(#eee 0 25%, #fff 0 50%) 0 0 / 16px 16px; max-width: 100%; }
.absent { width: 256px; height: 96px; border: 1px dashed #bbb; display: flex; align-items: center; justify-content: center; color: #777; font-size: 0.9em; padding: 0.5em; box-sizing: border-box; }
table { border-collapse: collapse; margin: 0.6em 0; } td, th { padding: 0.15em 0.8em 0.15em 0; text-align: left; vertical-align: top; }
pre { background: #f6f8fa; padding: 0.6em; overflow-x: auto; font-size: 12.5px; }
.message { white-space: pre-wrap; }
#kata-check { color: #555; font-size: 0.9em; }
";

/// What scripts a page may run besides its own inline one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scripts {
    /// Only the inline script, by hash.
    Inline,
    /// Also scripts from the page's own origin (`'self'`: the page's folder from `file://`, the
    /// server over HTTP), for the live page's `page-status.js`.
    InlineAndSelf,
}

/// The Content-Security-Policy of a page whose only inline script is `script`.
pub fn content_security_policy(script: &str, scripts: Scripts) -> String {
    let hash = super::base64::encode(&Sha256::digest(script.as_bytes()));
    let own = match scripts {
        Scripts::Inline => "",
        Scripts::InlineAndSelf => " 'self'",
    };
    format!(
        "default-src 'none'; img-src data:; style-src 'unsafe-inline'; script-src 'sha256-{hash}'{own}"
    )
}

/// The document up to and including `<body>`: charset, CSP, title and style. `body_attributes`
/// is written into the `<body>` tag as given (the caller escapes values).
pub fn head(
    title: &str,
    style: &str,
    script: &str,
    scripts: Scripts,
    body_attributes: &str,
) -> String {
    let mut html = String::with_capacity(1 << 20);
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"{}\">\n\
         <title>{}</title>\n<style>{BASE_STYLE}{style}</style>\n</head>\n<body{body_attributes}>\n",
        content_security_policy(script, scripts),
        escape(title),
    );
    html
}

/// The end of the document: the self-check's placeholder, the script, and the closing tags.
pub fn tail(script: &str) -> String {
    format!(
        "<p id=\"kata-check\">The page's self-check did not run (scripts are off).</p>\n\
         <script>{script}</script>\n</body>\n</html>\n"
    )
}

/// An image as a `data:image/png;base64,…` URI. Encoded fast, not small: a page is read once,
/// and the best compression (what `images::png_bytes` uses for the references, whose bytes are
/// hashed) spent most of a page's time on noisy particle images in a debug build.
pub fn png_data_uri(image: &RgbaImage) -> anyhow::Result<String> {
    use image::ImageEncoder;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut png,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    )
    .write_image(
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgba8,
    )?;
    Ok(format!(
        "data:image/png;base64,{}",
        super::base64::encode(&png)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_policy_names_the_script_by_hash_and_self_only_when_asked() {
        let inline = content_security_policy("x()", Scripts::Inline);
        assert!(inline.starts_with("default-src 'none'; img-src data:;"));
        assert!(inline.ends_with(&format!(
            "'sha256-{}'",
            crate::diff::base64::encode(&Sha256::digest(b"x()"))
        )));
        assert!(content_security_policy("x()", Scripts::InlineAndSelf).ends_with("' 'self'"));
        let page = head("a<b", "", "x()", Scripts::Inline, " data-x=\"1\"");
        assert!(page.contains("<title>a&lt;b</title>") && page.ends_with("<body data-x=\"1\">\n"));
    }
}
