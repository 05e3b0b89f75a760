//! wgpu's validation errors in the course's words.
//!
//! The child records each uncaptured wgpu error as its `Display` text (`gpu_errors` in the
//! response): "Validation Error", then "Caused by:" and one indented line per level, the call
//! first ("In Device::create_render_pipeline, label = 'Triangle Pipeline'") and the most
//! specific cause last. Each rule below recognises one cause by wgpu 24.0.5's wording (pinned
//! in the workspace), pulls out the numbers and names in it, and says what the student wrote
//! wrong and where to change it. wgpu's own text is kept under `original`. wgpu's words name
//! counts but no sizes, so a rule that must tell a wrong draw count from a wrong stride also
//! reads what the Rust's vertex layout says ([`VertexFacts`], from the interface check's
//! reading); without it, the rule says both and asserts neither.
//!
//! `cases.rs` makes every one of these mistakes for real on lavapipe; the snapshot test pins
//! what each becomes, so a wgpu upgrade that rewords a message fails a test instead of silently
//! falling back to the raw text.

#[cfg(test)]
mod cases;
mod rules;

use crate::diagnostic::Diagnostic;
use crate::report::Diagnosis;

pub use crate::interface::VertexFacts;

/// One wgpu error, taken apart.
#[derive(Debug, Clone)]
pub struct Parsed {
    /// The call that failed: `Device::create_render_pipeline`, `RenderPass::end`, ...
    pub call: String,
    /// The label of the object the call made, when wgpu names it (`Triangle Pipeline`).
    pub label: Option<String>,
    /// The cause lines below the call, outermost first.
    pub causes: Vec<String>,
}

impl Parsed {
    /// Splits wgpu's text into the call and its causes.
    pub fn new(text: &str) -> Parsed {
        let lines: Vec<&str> = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && *l != "Validation Error" && *l != "Caused by:")
            .collect();
        let (call, label, rest) = match lines.first() {
            Some(first) if first.starts_with("In ") => {
                let head = first.trim_start_matches("In ");
                let (call, label) = match head.split_once(", label = ") {
                    Some((c, l)) => (c, Some(l.trim_matches('\'').to_string())),
                    None => (head, None),
                };
                (
                    call.to_string(),
                    label.filter(|l| !l.is_empty()),
                    &lines[1..],
                )
            }
            _ => (String::new(), None, &lines[..]),
        };
        Parsed {
            call,
            label,
            causes: rest.iter().map(|s| s.to_string()).collect(),
        }
    }

    /// The most specific cause: wgpu's last line.
    pub fn cause(&self) -> &str {
        self.causes.last().map(String::as_str).unwrap_or(&self.call)
    }

    /// True when any cause line contains `needle`.
    pub fn mentions(&self, needle: &str) -> bool {
        self.causes.iter().any(|c| c.contains(needle))
    }

    /// The first cause line containing `needle`.
    pub fn line(&self, needle: &str) -> Option<&str> {
        self.causes
            .iter()
            .map(String::as_str)
            .find(|c| c.contains(needle))
    }
}

/// A translated error: a code for machines, the diagnostic for the student.
#[derive(Debug, Clone)]
pub struct Translated {
    /// Stable name of the mistake (`binding_visibility`, `bytes_per_row_alignment`, ...), or
    /// `follow_on` for an error that only reports an earlier one, `untranslated` for the rest.
    pub code: Diagnosis,
    /// Message and hints in course language; `original` holds wgpu's text.
    pub diagnostic: Diagnostic,
}

/// Translates one wgpu error text, knowing nothing of the Rust.
pub fn translate(text: &str) -> Translated {
    translate_with(text, &VertexFacts::default())
}

/// Translates one wgpu error text with what the Rust's vertex layout says.
pub fn translate_with(text: &str, facts: &VertexFacts) -> Translated {
    let parsed = Parsed::new(text);
    let (code, message, hints) = match rules::explain(&parsed, facts) {
        Some(found) => found,
        None => (
            Diagnosis::Untranslated,
            format!("wgpu rejected a call: {}", parsed.cause()),
            vec![format!(
                "The error is in {}: wgpu's full message is quoted with it.",
                where_(&parsed)
            )],
        ),
    };
    let mut diagnostic = Diagnostic::error(message);
    diagnostic.hints = hints;
    diagnostic.original = Some(text.to_string());
    Translated { code, diagnostic }
}

/// "Device::create_render_pipeline (label 'Triangle Pipeline')".
pub(crate) fn where_(p: &Parsed) -> String {
    match (&p.label, p.call.is_empty()) {
        (_, true) => "a wgpu call".to_string(),
        (Some(l), false) => format!("{} (label '{l}')", p.call),
        (None, false) => p.call.clone(),
    }
}

/// Translates the errors of one scene: follow-on errors (an invalid encoder, an invalid
/// command buffer, an object an earlier call failed to make) are dropped when a real cause
/// precedes them, and at most `limit` remain.
pub fn translate_all(errors: &[String], limit: usize) -> Vec<Translated> {
    translate_all_with(errors, limit, &VertexFacts::default())
}

/// [`translate_all`] with what the Rust's vertex layout says.
pub fn translate_all_with(errors: &[String], limit: usize, facts: &VertexFacts) -> Vec<Translated> {
    // Once a `Device::create_*` call failed, its object is invalid, and every pass or command
    // that uses it fails too: a bind group that could not be made cannot be set, so the draw
    // then reports "no bind group at index 0", whose hint would blame a set_bind_group call
    // the student wrote right. Those errors follow from the first; uploads and other creations
    // are judged on their own.
    let mut made_invalid = false;
    let all: Vec<Translated> = errors
        .iter()
        .map(|e| {
            let mut t = translate_with(e, facts);
            let call = Parsed::new(e).call;
            let creates = call.starts_with("Device::create_");
            if made_invalid && !creates && !call.starts_with("Queue::write") {
                t.code = Diagnosis::FollowOn;
            }
            made_invalid |= creates;
            t
        })
        .collect();
    let has_cause = all.iter().any(|t| t.code != Diagnosis::FollowOn);
    all.into_iter()
        .filter(|t| !has_cause || t.code != Diagnosis::FollowOn)
        .take(limit)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every mistake of the table, made on lavapipe, and what the student reads for it.
    #[test]
    fn each_real_wgpu_error_is_translated() {
        let gpu = cases::device();
        let mut table = String::new();
        let mut untranslated = Vec::new();
        for case in cases::CASES {
            let errors = cases::raise(&gpu, case);
            assert!(!errors.is_empty(), "{}: wgpu raised no error", case.name);
            let found = translate_all(&errors, 4);
            assert_eq!(found.len(), 1, "{}: {errors:#?}", case.name);
            let t = &found[0];
            if t.code == Diagnosis::Untranslated {
                untranslated.push(format!("{}: {}", case.name, errors[0]));
            }
            table.push_str(&format!(
                "## {} -> {}\n{}\n{}\n  wgpu: {}\n\n",
                case.name,
                t.code,
                t.diagnostic.message,
                t.diagnostic
                    .hints
                    .iter()
                    .map(|h| format!("  hint: {h}"))
                    .collect::<Vec<_>>()
                    .join("\n"),
                Parsed::new(&errors[0]).cause(),
            ));
        }
        assert!(untranslated.is_empty(), "untranslated: {untranslated:?}");
        insta::assert_snapshot!("wgpu_errors_translated", table);
    }

    #[test]
    fn follow_on_errors_are_dropped_after_a_cause() {
        let cause = "Validation Error\n\nCaused by:\n  In Queue::write_buffer\n    Usage flags BufferUsages(UNIFORM) of Buffer with 'U' label do not contain required usage flags BufferUsages(COPY_DST)\n";
        let follow = "Validation Error\n\nCaused by:\n  In a CommandEncoder\n    Command encoder is invalid\n";
        let found = translate_all(&[follow.to_string(), cause.to_string()], 4);
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].code, Diagnosis::BufferUsageMissing);
        assert_eq!(
            translate_all(&[follow.to_string()], 4)[0].code,
            Diagnosis::FollowOn
        );
    }

    #[test]
    fn errors_that_use_an_object_a_failed_call_made_follow_from_it() {
        let cause = "Validation Error\n\nCaused by:\n  In Device::create_bind_group, label = 'Time Bind Group'\n    Usage flags BufferUsages(COPY_DST | UNIFORM) of Buffer with 'Time Uniform Buffer' label do not contain required usage flags BufferUsages(STORAGE)\n";
        let set = "Validation Error\n\nCaused by:\n  In RenderPass::end, label = 'Pass'\n    BindGroup with 'Time Bind Group' label is invalid\n";
        let draw = "Validation Error\n\nCaused by:\n  In RenderPass::end, label = 'Pass'\n    In a draw command, kind: Draw\n    The current set RenderPipeline with 'P' label expects a BindGroup to be set at index 0\n";
        let found = translate_all(&[cause.to_string(), set.to_string(), draw.to_string()], 4);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].code, "buffer_usage_missing");
        // Without a failed creation before it, the draw's error is its own cause.
        assert_eq!(
            translate_all(&[draw.to_string()], 4)[0].code,
            "bind_group_not_set"
        );
    }

    #[test]
    fn unknown_errors_keep_wgpu_s_words() {
        let t = translate(
            "Validation Error\n\nCaused by:\n  In Device::create_sampler\n    Something new\n",
        );
        assert_eq!(t.code, Diagnosis::Untranslated);
        assert_eq!(t.diagnostic.message, "wgpu rejected a call: Something new");
        assert!(t
            .diagnostic
            .original
            .as_deref()
            .unwrap()
            .contains("Something new"));
    }
}
