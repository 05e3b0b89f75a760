//! The grader's WGSL step: parse and validate a student's shader the way wgpu 24 would, and
//! say what is wrong in the course's words.
//!
//! naga's messages stay available (`Diagnostic::original`), but the message and hints a student
//! reads are translations: types as WGSL spells them, expressions as the student wrote them,
//! and the line they wrote them on.

mod bounds;
mod entry_points;
mod function_errors;
mod guard;
mod interface_errors;
mod limits;
mod names;
mod parse_cx;
mod parse_errors;
mod parse_names;
mod parse_types;
mod render;
mod source;
mod statement_errors;
mod types;
mod validate_cx;
mod validate_errors;

#[cfg(test)]
mod tests;

use std::panic::{catch_unwind, AssertUnwindSafe};

use naga::valid::{Capabilities, ModuleInfo, ValidationFlags, Validator};

use kata_diagnostic::Diagnostic;
use render::{to_diagnostic, Finding};

pub use bounds::missing_length_guard;
pub use entry_points::{check_entry_points, parse_stage, EntryPointSpec};

/// The outcome of checking one WGSL file.
#[derive(Debug, Clone)]
pub struct WgslCheck {
    /// Everything found; empty when the shader is fine. naga stops at its first error, so
    /// there is at most one parse or validation error (the device-limit checks run only on a
    /// valid module and may add several).
    pub diagnostics: Vec<Diagnostic>,
    /// The parsed module, when the file parsed (even if it then failed validation).
    pub module: Option<naga::Module>,
    /// Validation results, when the module validated.
    pub info: Option<ModuleInfo>,
}

impl WgslCheck {
    /// True when there are no error diagnostics.
    pub fn is_ok(&self) -> bool {
        self.diagnostics
            .iter()
            .all(|d| d.severity != kata_diagnostic::Severity::Error)
    }
}

/// The naga capabilities wgpu 24 gives a device created with the default `DeviceDescriptor`
/// (`Features::empty()`) on an adapter with full downlevel support (lavapipe, desktop GPUs).
///
/// Mirrors `wgpu_core::device::create_validator` (wgpu-core 24.0.5, `src/device/mod.rs`):
/// every capability there comes from a feature, except `MULTISAMPLED_SHADING` and
/// `CUBE_ARRAY_TEXTURES`, which come from `DownlevelFlags` and are set on a full downlevel
/// device.
pub fn device_capabilities() -> Capabilities {
    Capabilities::MULTISAMPLED_SHADING | Capabilities::CUBE_ARRAY_TEXTURES
}

/// Parses and validates one WGSL file. `display_path` is the path the student knows: it is
/// what diagnostics name. `source` is the file's raw bytes.
pub fn check_wgsl(display_path: &str, source: &[u8]) -> WgslCheck {
    let mut diagnostics = Vec::new();
    let text = match std::str::from_utf8(source) {
        Ok(t) => t,
        Err(e) => return not_utf8(display_path, source, e.valid_up_to()),
    };
    // WGSL does not allow a byte-order mark; report it, then check the rest without it.
    // Editors do not show the mark, so lines and columns counted without it are theirs.
    let text = match text.strip_prefix('\u{feff}') {
        Some(rest) => {
            diagnostics.push(
                Diagnostic::error("the file starts with a byte-order mark (BOM), which WGSL does not allow")
                    .at(display_path, Some(1), Some(1))
                    .with_hint("save the file as UTF-8 without BOM (in VS Code: click the encoding in the status bar, then \"Save with Encoding\" and \"UTF-8\")"),
            );
            rest
        }
        None => text,
    };
    let toks = source::tokens(text);
    if toks.is_empty() {
        let what = if text.trim().is_empty() {
            "is empty"
        } else {
            "contains only comments"
        };
        diagnostics.push(
            Diagnostic::error(format!(
                "{display_path} {what}: there is no WGSL code to check"
            ))
            .at(display_path, None, None),
        );
        return WgslCheck {
            diagnostics,
            module: None,
            info: None,
        };
    }

    if let Some(d) = guard::too_deep(display_path, text, &toks) {
        diagnostics.push(d);
        return WgslCheck {
            diagnostics,
            module: None,
            info: None,
        };
    }
    drop(toks);
    match guard::guarded(display_path, || parse_and_validate(display_path, text)) {
        Ok((module, info, found)) => {
            diagnostics.extend(found);
            WgslCheck {
                diagnostics,
                module,
                info,
            }
        }
        Err(crash) => {
            diagnostics.push(*crash);
            WgslCheck {
                diagnostics,
                module: None,
                info: None,
            }
        }
    }
}

pub(crate) type Outcome = (Option<naga::Module>, Option<ModuleInfo>, Vec<Diagnostic>);

fn parse_and_validate(path: &str, src: &str) -> Outcome {
    let module = match naga::front::wgsl::parse_str(src) {
        Ok(m) => m,
        Err(e) => {
            let original = e.emit_to_string_with_path(src, path);
            let d = translated(path, src, &original, || {
                parse_errors::translate(src, &e, original.clone())
            });
            return (None, None, vec![d]);
        }
    };
    let mut validator = Validator::new(ValidationFlags::all(), device_capabilities());
    match validator.validate(&module) {
        Ok(info) => {
            let found = limits::check(src, &module, &info);
            let ds = found
                .into_iter()
                .map(|f| to_diagnostic(path, src, f))
                .collect();
            (Some(module), Some(info), ds)
        }
        Err(e) => {
            let original = e.emit_to_string_with_path(src, path);
            let d = translated(path, src, &original, || {
                validate_errors::translate(src, &module, &e, original.clone())
            });
            (Some(module), None, vec![d])
        }
    }
}

/// Runs a translation; if it panics, reports naga's own text rather than nothing.
fn translated(
    path: &str,
    src: &str,
    original: &str,
    translate: impl FnOnce() -> Finding,
) -> Diagnostic {
    match catch_unwind(AssertUnwindSafe(translate)) {
        Ok(f) => to_diagnostic(path, src, f),
        Err(_) => {
            let first = original
                .lines()
                .next()
                .unwrap_or("")
                .trim_start_matches("error: ");
            let mut d = Diagnostic::error(first.to_string()).at(path, None, None);
            d.rendered = original.to_string();
            d.original = Some(original.to_string());
            d
        }
    }
}

fn not_utf8(path: &str, bytes: &[u8], at: usize) -> WgslCheck {
    let valid = std::str::from_utf8(&bytes[..at]).unwrap_or("");
    let (line, column) = source::line_col(valid, valid.len());
    let utf16 = bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]);
    let message = if utf16 {
        "the file is saved as UTF-16; WGSL files must be UTF-8".to_string()
    } else {
        format!(
            "the file is not valid UTF-8: byte {at} (line {line}, column {column}), 0x{:02x}, is not part of a valid UTF-8 character",
            bytes[at]
        )
    };
    let d = Diagnostic::error(message)
        .at(path, Some(line), Some(column))
        .with_hint("save the file as UTF-8 (in VS Code: click the encoding in the status bar, then \"Save with Encoding\" and \"UTF-8\")")
        .with_hint("editors saving as Latin-1 or Windows-1252 store letters like `é` as one such byte; retype or delete the character there");
    WgslCheck {
        diagnostics: vec![d],
        module: None,
        info: None,
    }
}
