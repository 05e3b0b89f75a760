//! Types as WGSL writes them (`vec2<f32>`, not `Vector { size: Bi, .. }`), and the types of a
//! failed function's expressions.
//!
//! naga's validation errors carry types as IR values and expressions as handles; a student
//! needs the WGSL spelling and the text they wrote.

use naga::proc::{ResolveContext, ResolveError, TypeResolution};
use naga::{Expression, Function, Handle, Module, Scalar, ScalarKind, Span, TypeInner, VectorSize};

/// `f32`, `u32`, `bool`, ...
pub(crate) fn scalar_name(s: Scalar) -> String {
    let prefix = match s.kind {
        ScalarKind::Float => "f",
        ScalarKind::Sint => "i",
        ScalarKind::Uint => "u",
        ScalarKind::Bool => return "bool".into(),
        ScalarKind::AbstractInt => return "integer literal".into(),
        ScalarKind::AbstractFloat => return "float literal".into(),
    };
    format!("{prefix}{}", s.width as u32 * 8)
}

pub(crate) fn size_n(size: VectorSize) -> u32 {
    size as u32
}

/// A type handle's WGSL name: a struct's own name, else its shape.
pub(crate) fn handle_name(module: &Module, ty: Handle<naga::Type>) -> String {
    match module.types.get_handle(ty) {
        Ok(t) => match t.name {
            Some(ref n) => n.clone(),
            None => inner_name(module, &t.inner),
        },
        Err(_) => "a type".into(),
    }
}

/// A type's WGSL spelling.
pub(crate) fn inner_name(module: &Module, inner: &TypeInner) -> String {
    match *inner {
        TypeInner::Scalar(s) => scalar_name(s),
        TypeInner::Vector { size, scalar } => {
            format!("vec{}<{}>", size_n(size), scalar_name(scalar))
        }
        TypeInner::Matrix {
            columns,
            rows,
            scalar,
        } => {
            format!(
                "mat{}x{}<{}>",
                size_n(columns),
                size_n(rows),
                scalar_name(scalar)
            )
        }
        TypeInner::Atomic(s) => format!("atomic<{}>", scalar_name(s)),
        TypeInner::Pointer { base, .. } => format!("ptr<{}>", handle_name(module, base)),
        TypeInner::ValuePointer {
            size: Some(size),
            scalar,
            ..
        } => {
            format!("ptr<vec{}<{}>>", size_n(size), scalar_name(scalar))
        }
        TypeInner::ValuePointer {
            size: None, scalar, ..
        } => format!("ptr<{}>", scalar_name(scalar)),
        TypeInner::Array { base, size, .. } => match size {
            naga::ArraySize::Constant(n) => format!("array<{}, {n}>", handle_name(module, base)),
            _ => format!("array<{}>", handle_name(module, base)),
        },
        TypeInner::Struct { .. } => "a struct".into(),
        TypeInner::Image { .. } => "a texture".into(),
        TypeInner::Sampler { .. } => "sampler".into(),
        _ => "an unusual type".into(),
    }
}

/// The value type behind a pointer (`ptr<vec4<f32>>` is written to as `vec4<f32>`).
pub(crate) fn pointee_name(module: &Module, inner: &TypeInner) -> String {
    match *inner {
        TypeInner::Pointer { base, .. } => handle_name(module, base),
        TypeInner::ValuePointer {
            size: Some(size),
            scalar,
            ..
        } => inner_name(module, &TypeInner::Vector { size, scalar }),
        TypeInner::ValuePointer {
            size: None, scalar, ..
        } => scalar_name(scalar),
        ref other => inner_name(module, other),
    }
}

/// The element scalar of a number, vector or matrix type.
pub(crate) fn scalar_of(inner: &TypeInner) -> Option<Scalar> {
    match *inner {
        TypeInner::Scalar(s)
        | TypeInner::Vector { scalar: s, .. }
        | TypeInner::Matrix { scalar: s, .. } => Some(s),
        TypeInner::ValuePointer { scalar, .. } => Some(scalar),
        _ => None,
    }
}

/// The types of a function's expressions, as far as they can be worked out.
///
/// `naga::front::Typifier` would do, but it resolves every expression and indexes without
/// checking; a module that failed validation is exactly where that can go wrong, so this one
/// stops at the first expression it cannot type.
pub(crate) struct ExprTypes<'m> {
    module: &'m Module,
    fun: &'m Function,
    resolved: Vec<TypeResolution>,
}

impl<'m> ExprTypes<'m> {
    pub fn new(module: &'m Module, fun: &'m Function) -> Self {
        let ctx = ResolveContext::with_locals(module, &fun.local_variables, &fun.arguments);
        let mut resolved: Vec<TypeResolution> = Vec::new();
        for (_, expr) in fun.expressions.iter() {
            let r = ctx.resolve(expr, |h| {
                resolved
                    .get(h.index())
                    .ok_or(ResolveError::MissingSpecialType)
            });
            match r {
                Ok(r) => resolved.push(r),
                Err(_) => break,
            }
        }
        ExprTypes {
            module,
            fun,
            resolved,
        }
    }

    /// The type of an expression, if known.
    pub fn inner(&self, h: Handle<Expression>) -> Option<&TypeInner> {
        self.resolved
            .get(h.index())
            .map(|r| r.inner_with(&self.module.types))
    }

    /// The WGSL name of an expression's type, if known; a struct by its own name.
    pub fn name(&self, h: Handle<Expression>) -> Option<String> {
        Some(match self.resolved.get(h.index())? {
            TypeResolution::Handle(t) => handle_name(self.module, *t),
            TypeResolution::Value(inner) => inner_name(self.module, inner),
        })
    }

    /// The source text the expression came from, if it has a span.
    pub fn text<'s>(&self, src: &'s str, h: Handle<Expression>) -> Option<&'s str> {
        span_text(src, self.span(h)?)
    }

    /// The expression's span, when it has one.
    pub fn span(&self, h: Handle<Expression>) -> Option<Span> {
        if h.index() >= self.fun.expressions.len() {
            return None;
        }
        let span = self.fun.expressions.get_span(h);
        span.is_defined().then_some(span)
    }
}

/// The text under a span, when the span lies in the source.
pub(crate) fn span_text(src: &str, span: Span) -> Option<&str> {
    let r = span.to_range()?;
    src.get(r).filter(|t| !t.is_empty())
}

/// How to turn `expr` into a value of type `to`, e.g. `f32(n)` or `vec4f(p, 1.0)`.
pub(crate) fn conversion(
    module: &Module,
    expr: &str,
    from: Option<&TypeInner>,
    to: &TypeInner,
) -> String {
    if let (
        Some(&TypeInner::Vector {
            size: fs,
            scalar: fsc,
        }),
        &TypeInner::Vector {
            size: ts,
            scalar: tsc,
        },
    ) = (from, to)
    {
        let (from_n, to_n) = (size_n(fs), size_n(ts));
        if fsc == tsc && from_n + 1 == to_n {
            // The course's habit: w = 1.0 for positions and alpha = 1.0 for colours.
            let last = match (to_n, tsc.kind) {
                (4, ScalarKind::Float) => "1.0",
                (_, ScalarKind::Float) => "0.0",
                (4, _) => "1",
                _ => "0",
            };
            return format!("{}({expr}, {last})", ctor_name(module, to));
        }
        if fsc == tsc && from_n > to_n {
            return format!("{expr}.{}", &"xyzw"[..to_n as usize]);
        }
    }
    if let TypeInner::Scalar(s) = *to {
        if let Some(lit) = literal_as(expr, &scalar_name(s)) {
            return lit;
        }
    }
    format!("{}({expr})", ctor_name(module, to))
}

/// An integer literal rewritten as a literal of `to`: `1u` as f32 is `1.0`, `2.5` as u32 none.
pub(crate) fn literal_as(text: &str, to: &str) -> Option<String> {
    let t = text.trim();
    let digits = t.trim_end_matches(['u', 'i', 'f', 'h']);
    if digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit() || c == '.') {
        return None;
    }
    match to {
        "f32" if !digits.contains('.') => Some(format!("{digits}.0")),
        "f32" => Some(digits.to_string()),
        "u32" if !digits.contains('.') => Some(format!("{digits}u")),
        "i32" if !digits.contains('.') => Some(format!("{digits}i")),
        _ => None,
    }
}

/// The constructor the course writes for a type: `vec4f`, `vec3u`, else the type's name.
pub(crate) fn ctor_name(module: &Module, ty: &TypeInner) -> String {
    if let TypeInner::Vector { size, scalar } = *ty {
        let suffix = match (scalar.kind, scalar.width) {
            (ScalarKind::Float, 4) => "f",
            (ScalarKind::Sint, 4) => "i",
            (ScalarKind::Uint, 4) => "u",
            _ => return inner_name(module, ty),
        };
        return format!("vec{}{suffix}", size_n(size));
    }
    inner_name(module, ty)
}

/// Rewrites naga's debug dumps of types inside a message into WGSL spellings:
/// `Scalar(Scalar { kind: Float, width: 4 })` becomes `f32`, `Vector { size: Bi, scalar:
/// Scalar { kind: Uint, width: 4 } }` becomes `vec2<u32>`.
pub(crate) fn humanize_dumps(text: &str) -> String {
    let mut out = text.to_string();
    for (kind, prefix) in [("Float", "f"), ("Sint", "i"), ("Uint", "u")] {
        for width in [2u32, 4, 8] {
            let scalar = format!("Scalar {{ kind: {kind}, width: {width} }}");
            let name = format!("{prefix}{}", width * 8);
            for (size, n) in [("Bi", 2), ("Tri", 3), ("Quad", 4)] {
                out = out.replace(
                    &format!("Vector {{ size: {size}, scalar: {scalar} }}"),
                    &format!("vec{n}<{name}>"),
                );
                for (rows, r) in [("Bi", 2), ("Tri", 3), ("Quad", 4)] {
                    out = out.replace(
                        &format!("Matrix {{ columns: {size}, rows: {rows}, scalar: {scalar} }}"),
                        &format!("mat{n}x{r}<{name}>"),
                    );
                }
            }
            out = out.replace(&format!("Scalar({scalar})"), &name);
            out = out.replace(&scalar, &name);
        }
    }
    out = out.replace("Scalar(Scalar { kind: Bool, width: 1 })", "bool");
    out.replace("Scalar { kind: Bool, width: 1 }", "bool")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn humanizes_ir_dumps() {
        let raw = "Operation Add can't work with [1] (of type Vector { size: Bi, scalar: Scalar { kind: Float, width: 4 } }) and [4] (of type Scalar(Scalar { kind: Uint, width: 4 }))";
        assert_eq!(
            humanize_dumps(raw),
            "Operation Add can't work with [1] (of type vec2<f32>) and [4] (of type u32)"
        );
        assert_eq!(
            humanize_dumps(
                "Matrix { columns: Quad, rows: Quad, scalar: Scalar { kind: Float, width: 4 } }"
            ),
            "mat4x4<f32>"
        );
    }

    #[test]
    fn names_types_and_expressions() {
        let src = "fn f(p: vec2<f32>) -> f32 { let q = p * 2.0; return q.x; }";
        let module = naga::front::wgsl::parse_str(src).unwrap();
        let (_, fun) = module.functions.iter().next().unwrap();
        let types = ExprTypes::new(&module, fun);
        let names: Vec<_> = fun
            .expressions
            .iter()
            .filter_map(|(h, _)| types.name(h))
            .collect();
        assert!(names.contains(&"vec2<f32>".to_string()), "{names:?}");
        assert!(names.contains(&"f32".to_string()), "{names:?}");
    }

    #[test]
    fn conversions() {
        let module = naga::Module::default();
        let f32_ = TypeInner::Scalar(Scalar::F32);
        let u32_ = TypeInner::Scalar(Scalar::U32);
        assert_eq!(conversion(&module, "n", Some(&u32_), &f32_), "f32(n)");
        assert_eq!(
            conversion(&module, "a + b", Some(&u32_), &f32_),
            "f32(a + b)"
        );
        let v3 = TypeInner::Vector {
            size: VectorSize::Tri,
            scalar: Scalar::F32,
        };
        let v4 = TypeInner::Vector {
            size: VectorSize::Quad,
            scalar: Scalar::F32,
        };
        assert_eq!(conversion(&module, "p", Some(&v3), &v4), "vec4f(p, 1.0)");
        assert_eq!(conversion(&module, "c", Some(&v4), &v3), "c.xyz");
        assert_eq!(conversion(&module, "1u", Some(&u32_), &f32_), "1.0");
    }

    #[test]
    fn literals() {
        assert_eq!(literal_as("1u", "f32").as_deref(), Some("1.0"));
        assert_eq!(literal_as("3", "u32").as_deref(), Some("3u"));
        assert_eq!(literal_as("2.5", "u32"), None);
        assert_eq!(literal_as("n", "f32"), None);
    }
}
