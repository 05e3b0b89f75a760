//! What a parse-error translation may look at ([`Cx`]) and the helpers every case uses
//! (where the error is, its line). Below the dispatcher (`parse_errors`) and the cases that
//! extend `Cx` with their own methods (`parse_names`, `parse_types`): with the context in the
//! dispatcher, it and `parse_names` imported each other.

use std::ops::Range;

use super::source::{line_col, Token};

/// What a parse-error translation may look at.
pub(super) struct Cx<'a> {
    pub(super) src: &'a str,
    pub(super) toks: &'a [Token<'a>],
    /// naga's labels; the first is where naga located the error.
    pub(super) labels: &'a [(Range<usize>, String)],
    pub(super) at: Option<Range<usize>>,
}

impl Cx<'_> {
    pub(super) fn primary(&self) -> Range<usize> {
        self.at.clone().unwrap_or(0..0)
    }

    pub(super) fn line_of(&self, offset: usize) -> u32 {
        line_col(self.src, offset).0
    }
}
