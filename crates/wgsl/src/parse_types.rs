//! Parse errors about types: a declared type and its value disagree, an automatic conversion
//! WGSL does not make, a vector of the wrong size, assignment to a `let`, a name defined twice.

use std::ops::Range;

use super::parse_cx::Cx;
use super::render::Finding;
use super::types::literal_as;

impl Cx<'_> {
    pub(super) fn declared_type_mismatch(&self, rest: &str) -> Option<Finding> {
        let (name, rest) = rest.split_once("` is expected to be `")?;
        let (want, got) = rest.split_once("`, but got `")?;
        let got = got.strip_suffix('`')?;
        let at = self.primary();
        let mut f = Finding::new(format!(
            "`{name}` is declared as `{want}`, but its value is a `{got}`: WGSL never converts between number types automatically"
        ));
        let init = self.initializer(at.end);
        if let Some(init) = init.clone() {
            f = f
                .label(init, format!("this is a `{got}`"))
                .label(at, format!("declared as `{want}`"));
        } else {
            f = f.label(at, format!("declared as `{want}`"));
        }
        let text = init.map(|r| &self.src[r]);
        if let Some(lit) = text.and_then(|t| literal_as(t, want)) {
            f = f.hint(format!("write the value as a `{want}` literal: `{lit}`"));
        }
        let value = text.unwrap_or("...");
        Some(f.hint(format!(
            "or convert it: `{want}({value})`, or declare `{name}` as `{got}`"
        )))
    }

    /// The initializer after the name ending at `from`: `x: f32 = INIT;`.
    fn initializer(&self, from: usize) -> Option<Range<usize>> {
        let eq = self
            .toks
            .iter()
            .position(|t| t.start >= from && (t.is("=") || t.is(";")))?;
        if !self.toks[eq].is("=") {
            return None;
        }
        let mut depth = 0i32;
        let mut end = eq + 1;
        while end < self.toks.len() {
            match self.toks[end].text {
                "(" | "[" => depth += 1,
                ")" | "]" => depth -= 1,
                ";" if depth == 0 => break,
                _ => {}
            }
            end += 1;
        }
        (end > eq + 1).then(|| self.toks[eq + 1].start..self.toks[end - 1].end)
    }

    pub(super) fn auto_conversion(&self, rest: &str) -> Option<Finding> {
        let rest = rest.strip_prefix("elements of ").unwrap_or(rest);
        let (from, to) = rest.split_once("` to `")?;
        let (from, to) = (from.strip_prefix('`')?, to.strip_suffix('`')?);
        let dest = self.labels.first()?.0.clone();
        let value = self.labels.get(1).map(|l| l.0.clone());
        let from_scalar = from
            .rsplit_once('<')
            .map_or(from, |(_, s)| s.trim_end_matches('>'));
        let wanted = from.replace(from_scalar, to);
        let mut f = Finding::new(format!(
            "a `{from}` value is used where a `{wanted}` is needed: WGSL never converts between number types automatically"
        ))
        .label(dest, format!("a `{wanted}` is needed here"));
        if let Some(v) = value {
            f = f.label(v.clone(), format!("this is a `{from}`"));
            if let Some(lit) = literal_as(&self.src[v], to) {
                f = f.hint(format!("write the literal as a `{to}`: `{lit}`"));
            }
        }
        Some(f.hint(format!("convert the value explicitly: `{wanted}(...)`, or give it type `{wanted}` where it is declared")))
    }

    pub(super) fn bad_cast(&self, rest: &str) -> Option<Finding> {
        let (from, to) = rest.split_once(" to a ")?;
        let at = self.primary();
        let expr = self.src.get(at.clone()).unwrap_or("...");
        let mut f = Finding::new(format!(
            "a `{from}` cannot be turned into a `{to}`: the number of components differs"
        ))
        .label(at, format!("this is a `{from}`"));
        match (vec_size(from), vec_size(to)) {
            (Some((n, _)), Some((m, s))) if m == n + 1 => {
                let last = if m == 4 { "1.0" } else { "0.0" };
                let last = if s == "f32" { last } else { &last[..1] };
                f = f.hint(format!(
                    "add the missing component: `vec{m}<{s}>({expr}, {last})`"
                ));
            }
            (Some((n, _)), Some((m, _))) if m < n => {
                f = f.hint(format!(
                    "keep the components you need with a swizzle: `{expr}.{}`",
                    &"xyzw"[..m]
                ));
            }
            _ => {}
        }
        Some(f)
    }

    pub(super) fn bad_assignment(&self, original: &str) -> Finding {
        let target = self.labels.first().map(|l| l.0.clone()).unwrap_or(0..0);
        match self.labels.get(1) {
            Some((binding, _)) => {
                let name = &self.src[binding.clone()];
                Finding::new(format!(
                    "`{name}` is declared with `let`, so it cannot be given a new value"
                ))
                .label(target, "assigned here")
                .label(binding.clone(), "declared with `let`")
                .hint(format!(
                    "declare it with `var {name} = ...;` if its value must change"
                ))
            }
            None => {
                let mut f = Finding::new("this cannot be assigned to: only `var` variables and their fields or elements (and `read_write` storage) can change")
                    .label(target, "cannot assign here");
                for note in original
                    .lines()
                    .filter_map(|l| l.trim().strip_prefix("= note: "))
                {
                    f = f.hint(note);
                }
                f
            }
        }
    }

    pub(super) fn redefinition(&self, name: &str) -> Finding {
        let mut f = Finding::new(format!("`{name}` is defined twice"));
        f.labels = self.labels.to_vec();
        if let Some((first, _)) = self.labels.get(1) {
            f.message = format!(
                "`{name}` is defined twice (first on line {})",
                self.line_of(first.start)
            );
        }
        f.hint("rename one of them: names must be unique in their scope, and entry points and functions share one scope across the file")
    }
}

/// `vec3<f32>` -> (3, "f32").
fn vec_size(ty: &str) -> Option<(usize, &str)> {
    let rest = ty.strip_prefix("vec")?;
    let (n, scalar) = rest.split_once('<')?;
    Some((n.parse().ok()?, scalar.strip_suffix('>')?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    pub(super) fn vec_sizes() {
        assert_eq!(vec_size("vec3<f32>"), Some((3, "f32")));
        assert_eq!(vec_size("f32"), None);
    }
}
