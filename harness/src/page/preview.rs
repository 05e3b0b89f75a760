//! `check --preview`: the actual and expected images as thumbnails in the terminal, under each
//! failed scene, for terminals that show images; elsewhere one line that says how to open the
//! page. Never on by default, and nothing at all when stdout is not a terminal (CI logs).
//!
//! The escape sequences are written here rather than taken from a crate: viuer, the usual
//! choice, brings crossterm, console, termcolor, tempfile and more for what are two short
//! protocols over a PNG we already make:
//! - kitty's graphics protocol (kitty, WezTerm, Ghostty, Konsole): `ESC _ G f=100,a=T,m=1;
//!   <base64 chunk> ESC \`, in chunks of at most 4096 bytes, `m=0` on the last;
//! - iTerm2's inline images (iTerm2, WezTerm, mintty): `ESC ] 1337 ; File=inline=1;size=N:
//!   <base64> BEL`.
//!
//! Sixel terminals are not detected (that takes a query the terminal answers on stdin, which a
//! grader should not read); they get the line about the page.

use crate::diff::base64;
use image::{Rgba, RgbaImage};

/// A terminal image protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Protocol {
    /// kitty's graphics protocol.
    Kitty,
    /// iTerm2's inline images.
    Iterm2,
}

/// The protocol the terminal speaks, from the variables terminals set: kitty (`TERM` of
/// `xterm-kitty`, `KITTY_WINDOW_ID`), Ghostty (`TERM` of `xterm-ghostty`), iTerm2
/// (`TERM_PROGRAM` or `LC_TERMINAL` of `iTerm.app`/`iTerm2`), WezTerm (`TERM_PROGRAM`).
pub fn detect(var: impl Fn(&str) -> Option<String>) -> Option<Protocol> {
    let term = var("TERM").unwrap_or_default();
    let program = var("TERM_PROGRAM").unwrap_or_default();
    let lc_terminal = var("LC_TERMINAL").unwrap_or_default();
    if term == "xterm-kitty" || term == "xterm-ghostty" || var("KITTY_WINDOW_ID").is_some() {
        Some(Protocol::Kitty)
    } else if program == "iTerm.app" || lc_terminal == "iTerm2" || program == "WezTerm" {
        Some(Protocol::Iterm2)
    } else {
        None
    }
}

/// The thumbnail: the images side by side, each scaled (nearest pixel, so pixels stay sharp)
/// to fit `side` pixels, with a gap between them.
pub fn thumbnail(images: &[&RgbaImage], side: u32) -> RgbaImage {
    let gap = 8;
    let scaled: Vec<RgbaImage> = images
        .iter()
        .map(|image| {
            let (w, h) = image.dimensions();
            let factor = f64::from(side) / f64::from(w.max(h).max(1));
            let (tw, th) = (
                ((f64::from(w) * factor).round() as u32).max(1),
                ((f64::from(h) * factor).round() as u32).max(1),
            );
            RgbaImage::from_fn(tw, th, |x, y| {
                let sx = (u64::from(x) * u64::from(w) / u64::from(tw)) as u32;
                let sy = (u64::from(y) * u64::from(h) / u64::from(th)) as u32;
                *image.get_pixel(sx.min(w - 1), sy.min(h - 1))
            })
        })
        .collect();
    let width = scaled.iter().map(|i| i.width()).sum::<u32>()
        + gap * (scaled.len() as u32).saturating_sub(1);
    let height = scaled.iter().map(|i| i.height()).max().unwrap_or(1);
    let mut out = RgbaImage::from_pixel(width.max(1), height, Rgba([0, 0, 0, 0]));
    let mut x0 = 0;
    for image in &scaled {
        for (x, y, p) in image.enumerate_pixels() {
            out.put_pixel(x0 + x, y, *p);
        }
        x0 += image.width() + gap;
    }
    out
}

/// The escape sequence that shows a PNG inline.
pub fn escape_sequence(protocol: Protocol, png: &[u8]) -> String {
    let data = base64::encode(png);
    match protocol {
        Protocol::Kitty => {
            let chunks: Vec<&str> = data
                .as_bytes()
                .chunks(4096)
                .map(|c| std::str::from_utf8(c).expect("base64 is ASCII"))
                .collect();
            let mut out = String::with_capacity(data.len() + chunks.len() * 24);
            for (i, chunk) in chunks.iter().enumerate() {
                let more = u8::from(i + 1 < chunks.len());
                if i == 0 {
                    out.push_str(&format!("\x1b_Gf=100,a=T,q=2,m={more};{chunk}\x1b\\"));
                } else {
                    out.push_str(&format!("\x1b_Gm={more};{chunk}\x1b\\"));
                }
            }
            out
        }
        Protocol::Iterm2 => format!(
            "\x1b]1337;File=inline=1;size={};preserveAspectRatio=1:{data}\x07",
            png.len()
        ),
    }
}

/// Inserts `block` (lines, each indented like a check's body) after the body of the check
/// titled `title` in a text report. Returns false when the title is not found.
pub fn insert_after_check(text: &mut String, title: &str, block: &str) -> bool {
    let lines: Vec<&str> = text.lines().collect();
    let Some(start) = lines
        .iter()
        .position(|l| l.starts_with("  ") && !l.starts_with("      ") && l.contains(title))
    else {
        return false;
    };
    let end = start
        + 1
        + lines[start + 1..]
            .iter()
            .take_while(|l| l.starts_with("      "))
            .count();
    let mut out: Vec<String> = lines[..end].iter().map(|l| l.to_string()).collect();
    out.extend(block.lines().map(|l| format!("      {l}")));
    out.extend(lines[end..].iter().map(|l| l.to_string()));
    *text = out.join("\n") + "\n";
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terminals_are_detected_from_their_variables() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        assert_eq!(
            detect(env(&[("TERM", "xterm-kitty")])),
            Some(Protocol::Kitty)
        );
        assert_eq!(
            detect(env(&[("KITTY_WINDOW_ID", "1")])),
            Some(Protocol::Kitty)
        );
        assert_eq!(
            detect(env(&[("TERM_PROGRAM", "iTerm.app")])),
            Some(Protocol::Iterm2)
        );
        assert_eq!(detect(env(&[("TERM", "xterm-256color")])), None);
        assert_eq!(detect(env(&[])), None);
    }

    #[test]
    fn kitty_chunks_at_4096_and_iterm_sends_one_sequence() {
        let png = vec![7u8; 4000]; // 5336 base64 characters: two chunks
        let kitty = escape_sequence(Protocol::Kitty, &png);
        let parts: Vec<&str> = kitty.split("\x1b\\").filter(|p| !p.is_empty()).collect();
        assert_eq!(parts.len(), 2);
        assert!(parts[0].starts_with("\x1b_Gf=100,a=T,q=2,m=1;"));
        assert_eq!(parts[0].len() - "\x1b_Gf=100,a=T,q=2,m=1;".len(), 4096);
        assert!(parts[1].starts_with("\x1b_Gm=0;"));
        let joined: String = parts
            .iter()
            .map(|p| &p[p.find(';').unwrap() + 1..])
            .collect();
        assert_eq!(joined, base64::encode(&png));
        let iterm = escape_sequence(Protocol::Iterm2, b"abc");
        assert_eq!(
            iterm,
            "\x1b]1337;File=inline=1;size=3;preserveAspectRatio=1:YWJj\x07"
        );
    }

    #[test]
    fn thumbnails_sit_side_by_side_and_previews_go_under_their_check() {
        let a = RgbaImage::from_pixel(256, 256, Rgba([255, 0, 0, 255]));
        let b = RgbaImage::from_pixel(64, 32, Rgba([0, 0, 255, 255]));
        let t = thumbnail(&[&a, &b], 96);
        assert_eq!(t.dimensions(), (96 + 8 + 96, 96));
        assert_eq!(t.get_pixel(0, 0).0, [255, 0, 0, 255]);
        assert_eq!(t.get_pixel(104, 0).0, [0, 0, 255, 255]);
        assert_eq!(t.get_pixel(104, 60).0, [0, 0, 0, 0], "below the 2:1 image");
        let mut text = "ex2 T\n  ✓ files\n      ok\n  ✗ scene a [0/1]\n      bad\n      hint: x\n  ✗ scene b\nScore 0/1\n".to_string();
        assert!(insert_after_check(&mut text, "scene a", "IMG"));
        assert_eq!(
            text,
            "ex2 T\n  ✓ files\n      ok\n  ✗ scene a [0/1]\n      bad\n      hint: x\n      IMG\n  ✗ scene b\nScore 0/1\n"
        );
        assert!(!insert_after_check(&mut text, "scene z", "IMG"));
    }
}
