//! Keeping naga from taking the grader down: panics become diagnostics, and naga's recursion
//! gets a large stack and inputs it can survive.
//!
//! naga 24's parser and validator recurse once per nesting level and per operator in a chain
//! (`1.0 + 1.0 + ...`). In a debug build the default 8 MiB stack overflows at about 1,000
//! nested parentheses, and a stack overflow aborts the process: it cannot be caught. So naga
//! runs on its own thread with a 256 MiB stack (reserved, not committed: only what is used
//! costs memory), which measured here survives 20,000 nested parentheses and a 20,000-term
//! chain, and files beyond the limits below are refused before naga sees them.

use std::panic::{catch_unwind, AssertUnwindSafe};

use super::source::Token;
use super::Outcome;
use kata_diagnostic::Diagnostic;

const STACK_BYTES: usize = 256 << 20;
/// Deeper bracket nesting than any shader needs, far below what overflows the stack above.
const MAX_NESTING: usize = 1_000;
/// Tokens in one statement: a 4,096-element array constant has about 8,200.
const MAX_STATEMENT_TOKENS: usize = 16_384;

/// A diagnostic for a file nested too deeply or with a statement too long for naga.
pub(crate) fn too_deep(path: &str, src: &str, toks: &[Token]) -> Option<Diagnostic> {
    let (mut depth, mut run) = (0usize, 0usize);
    for t in toks {
        match t.text {
            "(" | "[" | "{" => depth += 1,
            ")" | "]" | "}" => depth = depth.saturating_sub(1),
            _ => {}
        }
        run = if matches!(t.text, ";" | "{" | "}") {
            0
        } else {
            run + 1
        };
        let (message, hint) = if depth > MAX_NESTING {
            (
                format!("brackets are nested more than {MAX_NESTING} deep here; the validator cannot check a file like this"),
                "split the expression into several `let` statements",
            )
        } else if run > MAX_STATEMENT_TOKENS {
            (
                format!("this statement is longer than {MAX_STATEMENT_TOKENS} tokens; the validator cannot check a file like this"),
                "split it into several `let` statements, or move large data into a buffer",
            )
        } else {
            continue;
        };
        let (line, column) = super::source::line_col(src, t.start);
        return Some(
            Diagnostic::error(message)
                .at(path, Some(line), Some(column))
                .with_hint(hint),
        );
    }
    None
}

/// Runs naga on a thread with a large stack; a panic becomes a diagnostic. (The default panic
/// hook still prints the panic: replacing the hook is process-wide and not safe while other
/// threads grade.)
pub(crate) fn guarded(
    path: &str,
    run: impl FnOnce() -> Outcome + Send,
) -> Result<Outcome, Box<Diagnostic>> {
    // `spawn_scoped` consumes its closure even when it fails, so the work waits in a slot
    // that this thread can still take it from if no thread could be made.
    let slot = std::sync::Mutex::new(Some(run));
    let take = || slot.lock().ok().and_then(|mut s| s.take());
    let outcome = std::thread::scope(|scope| {
        let builder = std::thread::Builder::new()
            .name("naga".into())
            .stack_size(STACK_BYTES);
        match builder.spawn_scoped(scope, || take().map(|r| r())) {
            Ok(handle) => handle.join(),
            Err(_) => catch_unwind(AssertUnwindSafe(|| take().map(|r| r()))),
        }
    });
    let outcome = outcome.map(|o| o.expect("the work is taken exactly once"));
    outcome.map_err(|panic| {
        let mut d = Diagnostic::error(
            "the WGSL validator crashed on this file; this is a bug in naga, not necessarily in your shader",
        )
        .at(path, None, None)
        .with_hint("look for unusual constructs near your latest change, and tell the course staff so they can report it");
        d.original = Some(panic_text(&*panic));
        Box::new(d)
    })
}

fn panic_text(panic: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = panic.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = panic.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}
