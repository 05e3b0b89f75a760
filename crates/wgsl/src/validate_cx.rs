//! What the translation of a validation error shares: the context every case may look at
//! ([`Cx`]), the function an error is in ([`Owner`]), and helpers the function- and
//! interface-level cases use (`capability`, `find_statement`, `stage_word`). Below the
//! dispatcher (`validate_errors`) and those cases (`function_errors`, `interface_errors`),
//! which each use them: in the dispatcher, they made it and its cases import each other.

use std::ops::Range;

use naga::valid::Capabilities;
use naga::{Block, Function, Module, ShaderStage, Span, Statement};

use super::render::Finding;
use super::source::{find_fn, Token};

/// What every translation may look at.
pub(crate) struct Cx<'a> {
    pub src: &'a str,
    pub toks: Vec<Token<'a>>,
    pub module: &'a Module,
    /// naga's spans with their labels (`naga::Expression [3]`, ...).
    pub spans: Vec<(Range<usize>, String)>,
}

/// The function an error is in.
#[derive(Clone, Copy)]
pub(crate) struct Owner<'a> {
    pub name: &'a str,
    pub stage: Option<ShaderStage>,
    pub fun: &'a Function,
}

impl Owner<'_> {
    /// "the vertex shader `vs_main`", "function `helper`".
    pub fn describe(&self) -> String {
        match self.stage {
            Some(s) => format!("the {} shader `{}`", stage_word(s), self.name),
            None => format!("function `{}`", self.name),
        }
    }
}

pub(crate) fn stage_word(stage: ShaderStage) -> &'static str {
    match stage {
        ShaderStage::Vertex => "vertex",
        ShaderStage::Fragment => "fragment",
        ShaderStage::Compute => "compute",
    }
}

impl<'a> Cx<'a> {
    /// The range of a function's name where it is defined, for errors without a span.
    pub fn fn_name_range(&self, name: &str) -> Option<Range<usize>> {
        find_fn(&self.toks, name).map(|p| self.toks[p.name].range())
    }
}

/// A shader that needs a device feature the default device lacks.
pub(crate) fn capability(c: Capabilities) -> Finding {
    let what = if c.contains(Capabilities::FLOAT64) {
        "`f64` needs the `SHADER_F64` device feature"
    } else if c.contains(Capabilities::PUSH_CONSTANT) {
        "`var<push_constant>` needs the `PUSH_CONSTANTS` device feature"
    } else if c.contains(Capabilities::SHADER_INT64) {
        "`i64`/`u64` need the `SHADER_INT64` device feature"
    } else if c.contains(Capabilities::PRIMITIVE_INDEX) {
        "`@builtin(primitive_index)` needs the `SHADER_PRIMITIVE_INDEX` device feature"
    } else {
        "this needs a device feature"
    };
    Finding::new(format!(
        "{what}, which the course's device (created with default features) does not have"
    ))
    .hint("use `f32`, `i32` and `u32` and plain WGSL: every exercise can be solved without extra features")
}

/// The span of the first statement in `block` (or nested blocks) that `want` accepts.
pub(crate) fn find_statement(block: &Block, want: &dyn Fn(&Statement) -> bool) -> Option<Span> {
    for (stmt, span) in block.span_iter() {
        if want(stmt) {
            return Some(*span);
        }
        let nested = match *stmt {
            Statement::Block(ref b) => find_statement(b, want),
            Statement::If {
                ref accept,
                ref reject,
                ..
            } => find_statement(accept, want).or_else(|| find_statement(reject, want)),
            Statement::Loop {
                ref body,
                ref continuing,
                ..
            } => find_statement(body, want).or_else(|| find_statement(continuing, want)),
            Statement::Switch { ref cases, .. } => {
                cases.iter().find_map(|c| find_statement(&c.body, want))
            }
            _ => None,
        };
        if nested.is_some() {
            return nested;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_statements() {
        let src = "fn f(x: f32) -> f32 { if x > 0.0 { return 1.0; } return 2.0; }";
        let module = naga::front::wgsl::parse_str(src).unwrap();
        let (_, fun) = module.functions.iter().next().unwrap();
        let span = find_statement(&fun.body, &|s| matches!(s, Statement::Return { .. })).unwrap();
        assert_eq!(&src[span.to_range().unwrap()], "return 1.0;");
    }
}
