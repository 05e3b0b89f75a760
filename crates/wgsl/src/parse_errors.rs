//! naga's WGSL parse errors in course language: dispatch, and the syntax errors (unexpected
//! tokens, a missing `;` or `}`).
//!
//! `ParseError` exposes only its message and labels, so translations match the message text
//! (naga 24's wording, pinned with the crate) and look at the source around the labels. Name
//! and type errors are in `parse_names` and `parse_types`.

use std::ops::Range;

use naga::front::wgsl::ParseError;

use super::names;
use super::render::Finding;
use super::source::{tokens, Kind, Token};

/// Translates one parse error; `original` is naga's own drawing of it.
pub(crate) fn translate(src: &str, err: &ParseError, original: String) -> Finding {
    let labels: Vec<(Range<usize>, String)> = err
        .labels()
        .filter_map(|(span, text)| Some((span.to_range()?, text.to_string())))
        .collect();
    let at = labels.first().map(|l| l.0.clone());
    let toks = tokens(src);
    let cx = Cx {
        src,
        toks: &toks,
        labels: &labels,
        at,
    };
    let msg = err.message();
    let mut f = cx
        .translate(msg, &original)
        .unwrap_or_else(|| Finding::new(msg));
    if f.labels.is_empty() {
        f.labels = labels;
    }
    f.original(original)
}

// The context every parse-error translation shares (`parse_cx.rs`), below this dispatcher
// and the name and type cases (`parse_names`, `parse_types`) that extend it.
use super::parse_cx::Cx;

/// `text` between `prefix` and `suffix`, when it has that shape.
fn strip<'m>(text: &'m str, prefix: &str, suffix: &str) -> Option<&'m str> {
    text.strip_prefix(prefix)?.strip_suffix(suffix)
}

impl<'a> Cx<'a> {
    fn translate(&self, msg: &str, original: &str) -> Option<Finding> {
        if let Some(name) = strip(msg, "unknown builtin: `", "`") {
            return Some(self.unknown_builtin(name));
        }
        if let Some(name) =
            strip(msg, "unknown type: `", "`").or_else(|| strip(msg, "unknown scalar type: `", "`"))
        {
            return Some(self.unknown_type(name));
        }
        if let Some(name) = strip(msg, "no definition in scope for identifier: `", "`") {
            return Some(self.unknown_ident(name));
        }
        if let Some(name) = strip(msg, "invalid field accessor `", "`") {
            return Some(self.bad_field(name));
        }
        if msg == "workgroup size is missing on compute shader entry point" {
            return Some(self.missing_workgroup_size());
        }
        if let Some(rest) = msg.strip_prefix("the type of `") {
            return self.declared_type_mismatch(rest);
        }
        if let Some(rest) = msg.strip_prefix("automatic conversions cannot convert ") {
            return self.auto_conversion(rest);
        }
        if let Some(rest) = msg.strip_prefix("cannot cast a ") {
            return self.bad_cast(rest);
        }
        if msg == "invalid left-hand side of assignment" {
            return Some(self.bad_assignment(original));
        }
        if let Some(name) = strip(msg, "redefinition of `", "`") {
            return Some(self.redefinition(name));
        }
        if let Some(name) = strip(msg, "unknown attribute: `", "`") {
            return Some(super::parse_names::unknown_attribute(name));
        }
        if let Some(name) = strip(msg, "unknown access: `", "`") {
            return Some(
                Finding::new(format!("`{name}` is not an access mode: storage buffers are `read` or `read_write`"))
                    .hint("write `var<storage, read>` for a buffer the shader only reads, `var<storage, read_write>` for one it writes"),
            );
        }
        if let Some(name) = strip(msg, "unknown address space: `", "`") {
            let spaces = ["function", "private", "workgroup", "uniform", "storage"];
            let mut f = Finding::new(format!("`{name}` is not an address space"));
            if let Some(s) = names::closest(name, spaces) {
                f = f.hint(format!("did you mean `{s}`?"));
            }
            return Some(f.hint("the address spaces are `uniform`, `storage`, `workgroup`, `private` and `function`"));
        }
        if let Some(index) = strip(msg, "Index ", "").and_then(|r| r.split(' ').next()) {
            if msg.contains(" is out of bounds for expression ") {
                return Some(self.out_of_bounds(index));
            }
        }
        if let Some(name) = strip(
            msg,
            "expected an image, but found `",
            "` which is not an image",
        ) {
            return Some(
                Finding::new(format!(
                    "`{name}` is not a texture, but this texture function takes a texture first"
                ))
                .label(self.primary(), "not a texture")
                .hint("the order is texture, sampler, coordinates: `textureSample(t, s, uv)`"),
            );
        }
        if msg.starts_with("wrong number of arguments: ") {
            return Some(self.wrong_argument_count(msg));
        }
        if msg.starts_with("expected ") && msg.contains(", found ") {
            return Some(self.unexpected(msg));
        }
        None
    }

    fn wrong_argument_count(&self, msg: &str) -> Finding {
        let at = self.primary();
        let callee = self.src.get(at.clone()).unwrap_or("this function");
        let counts = msg.trim_start_matches("wrong number of arguments: ");
        let f = Finding::new(format!(
            "`{callee}` is called with the wrong number of arguments ({counts})"
        ))
        .label(at, "wrong number of arguments");
        match names::signature(callee) {
            Some(sig) => f.hint(format!("it is called as `{sig}`")),
            None => f,
        }
    }

    fn missing_workgroup_size(&self) -> Finding {
        let at = self.primary();
        let fn_name = self
            .toks
            .iter()
            .position(|t| t.start >= at.end && t.is("fn"))
            .and_then(|i| self.toks.get(i + 1))
            .map_or("the compute shader".to_string(), |t| {
                format!("`{}`", t.text)
            });
        Finding::new(format!(
            "{fn_name} has no `@workgroup_size`: a `@compute` entry point must say how many invocations each workgroup runs"
        ))
        .label(at, "needs `@workgroup_size(...)`")
        .hint("write `@compute @workgroup_size(64)`, as the course does; then dispatch `(n + 63) / 64` workgroups for n items")
    }

    /// `the type of `x` is expected to be `f32`, but got `u32``: a typed declaration whose
    /// initializer has another type.
    fn unexpected(&self, msg: &str) -> Finding {
        let (expected, found) = msg
            .trim_start_matches("expected ")
            .split_once(", found ")
            .unwrap_or(("", ""));
        let found = found.trim_matches('"');
        let at = self.primary();
        let prev = self.toks.iter().rev().find(|t| t.end <= at.start);
        if found.is_empty() {
            return self.unexpected_end(expected);
        }
        if expected == "`;`" {
            if let Some(p) = prev.filter(|p| self.line_of(p.end) < self.line_of(at.start)) {
                let line = self.line_of(p.end);
                return Finding::new(format!("missing `;` at the end of line {line}"))
                    .label(p.end..p.end, "add `;` here")
                    .hint(format!(
                        "end the statement `{}` with `;`",
                        self.statement_before(p.end).trim()
                    ));
            }
            let extra = match found {
                ")" => Some("("),
                "]" => Some("["),
                _ => None,
            };
            if let Some(open) = extra {
                return Finding::new(format!("one `{found}` too many: it closes nothing"))
                    .label(at, "unmatched")
                    .hint(format!(
                        "remove this `{found}`, or add the `{open}` it should close"
                    ));
            }
        }
        if expected == "`<`"
            && prev.is_some_and(|p| p.text.starts_with("vec") || p.text.starts_with("mat"))
        {
            let p = prev.map_or("vec3", |p| p.text);
            return Finding::new(format!("`{p}` needs its component type: write `{p}<f32>`"))
                .label(at, "expected `<`")
                .hint(format!("`{p}<f32>` (or the short form `{p}f`) is a vector of f32; write the type out in declarations, or leave it off entirely: `let a = {p}(1.0, 0.0, 0.0);`"));
        }
        let mut f = Finding::new(format!("expected {expected} here, but found `{found}`"));
        if expected.starts_with("global item") {
            f = f.label(at, "not a declaration");
            f.message = format!("`{found}` cannot start a declaration here: expected `fn`, `struct`, `var`, `const` or `alias`");
            if matches!(
                found,
                "void"
                    | "float"
                    | "vec4"
                    | "vec3"
                    | "uniform"
                    | "layout"
                    | "precision"
                    | "in"
                    | "out"
                    | "#"
                    | "attribute"
                    | "varying"
            ) {
                f = f.hint("this looks like GLSL: in WGSL a function is `fn name(arg: type) -> type { ... }` and the stage is an attribute (`@vertex`, `@fragment`, `@compute`)");
            } else {
                f = f.hint("check the line above for an unfinished declaration or an extra `}`");
            }
        } else {
            f = f.label(at, format!("expected {expected}"));
        }
        f
    }

    /// naga gives no span for a constant index out of range; when exactly one swizzle in the
    /// file uses that component (`.w` for index 3), point at it.
    fn out_of_bounds(&self, index: &str) -> Finding {
        let mut f = Finding::new(format!("a vector component or array index is out of range (index {index})"))
            .hint("a vec2 has components x, y; a vec3 x, y, z; only a vec4 has w (the same for r, g, b, a)")
            .hint("constant array indices must be smaller than the array's length");
        let Ok(i) = index.parse::<usize>() else {
            return f;
        };
        let (xyzw, rgba) = (["x", "y", "z", "w"].get(i), ["r", "g", "b", "a"].get(i));
        let swizzles: Vec<&Token> = (1..self.toks.len())
            .filter(|&k| self.toks[k - 1].is(".") && self.toks[k].kind == Kind::Ident)
            .map(|k| &self.toks[k])
            .filter(|t| {
                let all_xyzw = t.text.chars().all(|c| "xyzw".contains(c));
                let all_rgba = t.text.chars().all(|c| "rgba".contains(c));
                (all_xyzw && xyzw.is_some_and(|l| t.text.contains(l)))
                    || (all_rgba && rgba.is_some_and(|l| t.text.contains(l)))
            })
            .collect();
        if let [only] = swizzles.as_slice() {
            f.message = format!(
                "`.{}` reads component {index}, which this vector does not have",
                only.text
            );
            f = f.label(only.range(), "out of range");
        }
        f
    }

    /// The file ended in the middle of something: usually a `}` is missing.
    fn unexpected_end(&self, expected: &str) -> Finding {
        let end = self.src.len();
        let mut open: Vec<&Token> = Vec::new();
        for t in self.toks {
            match t.text {
                "{" | "(" | "[" => open.push(t),
                "}" | ")" | "]" => {
                    open.pop();
                }
                _ => {}
            }
        }
        let mut f = Finding::new(format!("the file ends too early: expected {expected}"));
        if let Some(unclosed) = open.last() {
            let close = match unclosed.text {
                "{" => "}",
                "(" => ")",
                _ => "]",
            };
            let line = self.line_of(unclosed.start);
            f.message = format!(
                "the file ends before the `{}` on line {line} is closed",
                unclosed.text
            );
            f = f
                .label(end..end, format!("expected `{close}` before the end"))
                .label(unclosed.range(), "opened here")
                .hint(format!("add the missing `{close}`"));
        } else {
            f = f.label(end..end, format!("expected {expected}"));
        }
        f
    }

    /// The text of the statement that ends at `end` (from the previous `;`, `{` or `}`).
    fn statement_before(&self, end: usize) -> &'a str {
        let start = self
            .toks
            .iter()
            .rev()
            .find(|t| t.end <= end && (t.is(";") || t.is("{") || t.is("}")))
            .map_or(0, |t| t.end);
        self.src.get(start..end).unwrap_or("")
    }
}
