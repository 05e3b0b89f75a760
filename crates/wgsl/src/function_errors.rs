//! Errors inside a function body: dispatch, and expression-level errors (mixed number types,
//! literals that cannot be typed, swizzles, built-in function arguments). Statement-level
//! errors are in `statement_errors`.
//!
//! naga names expressions by handle; we name them by the text the student wrote (or the `let`
//! name the handle was bound to) and give their types in WGSL spelling.

use naga::valid::{ComposeError, ExpressionError, FunctionError, LiteralError, WidthError};
use naga::{BinaryOperator, Expression, Handle, ScalarKind, Statement, TypeInner};

use super::render::Finding;
use super::types::{conversion, scalar_of, ExprTypes};
use super::validate_cx::{capability, find_statement, Cx, Owner};

/// Translates a `FunctionError` of `owner`.
pub(crate) fn function(cx: &Cx, owner: Owner, err: &FunctionError) -> Option<Finding> {
    let t = ExprTypes::new(cx.module, owner.fun);
    let fx = Fx { cx, owner, t: &t };
    match *err {
        FunctionError::Expression { handle, ref source } => fx.expression(handle, source),
        FunctionError::InvalidReturnType(value) => fx.bad_return(value),
        FunctionError::InvalidStoreTypes { pointer, value } => fx.bad_store(pointer, value),
        FunctionError::InvalidStorePointer(pointer) => fx.read_only_store(pointer),
        FunctionError::InvalidIfType(cond) => fx.non_bool_if(cond),
        FunctionError::InvalidCall {
            function,
            ref error,
        } => fx.bad_call(function, error),
        FunctionError::MissingCapability(c) => Some(capability(c)),
        _ => None,
    }
}

/// A function being explained: its owner and its expressions' types.
pub(super) struct Fx<'a> {
    pub(super) cx: &'a Cx<'a>,
    pub(super) owner: Owner<'a>,
    pub(super) t: &'a ExprTypes<'a>,
}

fn op_symbol(op: BinaryOperator) -> &'static str {
    use BinaryOperator as B;
    match op {
        B::Add => "+",
        B::Subtract => "-",
        B::Multiply => "*",
        B::Divide => "/",
        B::Modulo => "%",
        B::Equal => "==",
        B::NotEqual => "!=",
        B::Less => "<",
        B::LessEqual => "<=",
        B::Greater => ">",
        B::GreaterEqual => ">=",
        B::And => "&",
        B::ExclusiveOr => "^",
        B::InclusiveOr => "|",
        B::LogicalAnd => "&&",
        B::LogicalOr => "||",
        B::ShiftLeft => "<<",
        B::ShiftRight => ">>",
    }
}

impl Fx<'_> {
    /// What the student calls an expression: its `let` name, else its source text.
    pub(super) fn call(&self, h: Handle<Expression>) -> String {
        if let Some(name) = self.owner.fun.named_expressions.get(&h) {
            return name.clone();
        }
        if let Some(text) = self.t.text(self.cx.src, h) {
            return text.to_string();
        }
        // Loads of variables (`i` in `i < n` for a `var i`) have no span: name the variable.
        let fun = self.owner.fun;
        let named = match fun.expressions.try_get(h) {
            Ok(&Expression::Load { pointer }) => return self.call(pointer),
            Ok(&Expression::LocalVariable(v)) => fun
                .local_variables
                .try_get(v)
                .ok()
                .and_then(|v| v.name.clone()),
            Ok(&Expression::GlobalVariable(g)) => self
                .cx
                .module
                .global_variables
                .try_get(g)
                .ok()
                .and_then(|g| g.name.clone()),
            Ok(&Expression::FunctionArgument(i)) => {
                fun.arguments.get(i as usize).and_then(|a| a.name.clone())
            }
            _ => None,
        };
        named.unwrap_or_else(|| "this value".into())
    }

    /// The expression behind an implicit splat (`v + n` splats `n` to a vector).
    fn unsplat(&self, h: Handle<Expression>) -> Handle<Expression> {
        match self.owner.fun.expressions.try_get(h) {
            Ok(&Expression::Splat { value, .. }) => value,
            _ => h,
        }
    }

    pub(super) fn ty(&self, h: Handle<Expression>) -> String {
        self.t.name(h).unwrap_or_else(|| "value".into())
    }

    pub(super) fn range(&self, h: Handle<Expression>) -> Option<std::ops::Range<usize>> {
        self.t.span(h)?.to_range()
    }

    pub(super) fn statement(
        &self,
        want: &dyn Fn(&Statement) -> bool,
    ) -> Option<std::ops::Range<usize>> {
        find_statement(&self.owner.fun.body, want)?.to_range()
    }

    fn expression(&self, h: Handle<Expression>, err: &ExpressionError) -> Option<Finding> {
        match *err {
            ExpressionError::InvalidBinaryOperandTypes {
                op,
                lhs_expr,
                ref lhs_type,
                rhs_expr,
                ref rhs_type,
            } => Some(self.mixed_operands(h, op, (lhs_expr, lhs_type), (rhs_expr, rhs_type))),
            ExpressionError::Literal(LiteralError::Width(WidthError::Abstract)) => {
                self.abstract_literal(h)
            }
            ExpressionError::Literal(LiteralError::Width(WidthError::MissingCapability {
                ..
            })) => Some(capability(naga::valid::Capabilities::FLOAT64)),
            ExpressionError::InvalidSwizzleComponent(component, size) => {
                let letter = ["x", "y", "z", "w"][component as usize];
                let n = size as usize;
                Some(
                    Finding::new(format!(
                        "`{}` reads component `{letter}` of a vec{n}, which has only {}",
                        self.call(h),
                        ["`x`", "`y`", "`z`", "`w`"][..n].join(", ")
                    ))
                    .hint("a vec2 has x, y; a vec3 x, y, z; a vec4 x, y, z, w (or r, g, b, a)"),
                )
            }
            ExpressionError::InvalidArgumentType(fun, index, _) => {
                self.bad_math_args(h, fun, index)
            }
            ExpressionError::Compose(ComposeError::ComponentCount { given, expected }) => {
                let what = self.t.name(h).unwrap_or_else(|| "this value".into());
                let f = Finding::new(format!(
                    "`{}` gets {given} components, but a `{what}` has {expected}",
                    self.call(h)
                ));
                Some(self.at(f, h, "wrong number of components").hint(format!(
                    "pass {expected} components in total: a vector argument counts as its size, so `vec4f(v.xy, 0.0, 1.0)` or `vec4f(rgb, 1.0)` work"
                )))
            }
            ExpressionError::Compose(ComposeError::ComponentType { index }) => {
                let f = Finding::new(format!(
                    "component {} of `{}` has the wrong type",
                    index + 1,
                    self.call(h)
                ));
                Some(self.at(f, h, "wrong component type").hint(
                    "every component must have the vector's element type: convert with `f32(...)`, `u32(...)` or `i32(...)`",
                ))
            }
            ExpressionError::ExpectedImageType(_) | ExpressionError::ExpectedSamplerType(_) => {
                let f = Finding::new(
                    "a texture function got its arguments in the wrong order or of the wrong kind: it needs a texture, then a sampler",
                );
                Some(self.at(f, h, "this call").hint(
                    "write `textureSample(t, s, uv)`: the `texture_2d<f32>` binding, the `sampler` binding, then the coordinates",
                ))
            }
            ExpressionError::InvalidPointerType(pointer) => self.runtime_array_value(h, pointer),
            _ => None,
        }
    }

    /// Labels a finding at expression `h` when it has a span.
    fn at(&self, f: Finding, h: Handle<Expression>, label: &str) -> Finding {
        match self.range(h) {
            Some(r) => f.label(r, label),
            None => f,
        }
    }

    /// `arrayLength(particles)`: a runtime-sized array used as a value.
    fn runtime_array_value(
        &self,
        h: Handle<Expression>,
        pointer: Handle<Expression>,
    ) -> Option<Finding> {
        let TypeInner::Pointer { base, .. } = *self.t.inner(pointer)? else {
            return None;
        };
        let TypeInner::Array {
            size: naga::ArraySize::Dynamic,
            ..
        } = self.cx.module.types.get_handle(base).ok()?.inner
        else {
            return None;
        };
        let name = self.call(pointer);
        let f = Finding::new(format!(
            "`{name}` is a runtime-sized array, which cannot be copied into a value"
        ));
        Some(self.at(f, h, "used as a value").hint(format!(
            "index it (`{name}[i]`); `arrayLength` takes a pointer: `arrayLength(&{name})`"
        )))
    }

    fn mixed_operands(
        &self,
        h: Handle<Expression>,
        op: BinaryOperator,
        (lhs, lty): (Handle<Expression>, &TypeInner),
        (rhs, rty): (Handle<Expression>, &TypeInner),
    ) -> Finding {
        let m = self.cx.module;
        // Describe what the student wrote: `n` (u32), not the vec2<u32> naga splatted it to.
        let (lhs, rhs) = (self.unsplat(lhs), self.unsplat(rhs));
        let lt = self.t.inner(lhs).cloned().unwrap_or_else(|| lty.clone());
        let rt = self.t.inner(rhs).cloned().unwrap_or_else(|| rty.clone());
        let (ln, rn) = (
            super::types::inner_name(m, &lt),
            super::types::inner_name(m, &rt),
        );
        let (ltext, rtext) = (self.call(lhs), self.call(rhs));
        let sym = op_symbol(op);
        let whole = self
            .t
            .text(self.cx.src, h)
            .map_or(format!("{ltext} {sym} {rtext}"), str::to_string);
        let mut f = Finding::new(String::new());
        if let Some(r) = self.range(h) {
            f = f.label(r, format!("`{ln}` {sym} `{rn}`"));
        }
        match (scalar_of(&lt), scalar_of(&rt)) {
            (Some(ls), Some(rs)) if ls.kind != rs.kind => {
                f.message = format!(
                    "`{whole}` mixes `{ltext}`, a `{ln}`, with `{rtext}`, a `{rn}`: WGSL never converts between f32, i32 and u32 automatically"
                );
                // Convert toward f32 when one side is a float: that is nearly always the intent.
                let (fix_lhs, target) = if rs.kind == ScalarKind::Float {
                    (true, rs)
                } else {
                    (false, ls)
                };
                let (text, from) = if fix_lhs {
                    (&ltext, &lt)
                } else {
                    (&rtext, &rt)
                };
                let to = with_scalar(from, target);
                let conv = conversion(m, text, Some(from), &to);
                let fixed = if fix_lhs {
                    format!("{conv} {sym} {rtext}")
                } else {
                    format!("{ltext} {sym} {conv}")
                };
                let f = f.hint(format!("convert one side explicitly: `{fixed}`"));
                if ls.kind != ScalarKind::Float && rs.kind != ScalarKind::Float {
                    // i32 against u32 is nearly always a loop counter against `arrayLength` or an
                    // index: both u32.
                    return f.hint("or make both `u32`: start a counter as `var i = 0u;` (`arrayLength` and `@builtin` indices are u32)");
                }
                f.hint("or declare the value with the type you need (a literal: `1.0` is f32, `1u` u32, `1i` i32)")
            }
            (Some(_), Some(_)) => {
                f.message = format!("`{whole}` combines a `{ln}` with a `{rn}`: `{sym}` needs operands of matching shapes");
                f.hint("pick components with a swizzle (`v.xy`), or build the bigger vector (`vec4f(v, 1.0)`); a matrix times a vector needs as many columns as the vector has components")
            }
            _ => {
                f.message = format!("`{sym}` cannot combine a `{ln}` with a `{rn}` (`{whole}`)");
                f
            }
        }
    }

    /// naga 24 reports `u32 >= 1.0` (a float literal next to an integer) as an abstract literal
    /// left in a runtime expression; say what the student mixed.
    fn abstract_literal(&self, lit: Handle<Expression>) -> Option<Finding> {
        let text = self.t.text(self.cx.src, lit)?.to_string();
        let parent = self
            .owner
            .fun
            .expressions
            .iter()
            .find_map(|(ph, e)| match *e {
                Expression::Binary { op, left, right } if left == lit => {
                    Some((ph, op, right, true))
                }
                Expression::Binary { op, left, right } if right == lit => {
                    Some((ph, op, left, false))
                }
                _ => None,
            });
        let mut f = Finding::new(format!("the literal `{text}` cannot be given a type here"));
        if let Some(r) = self.range(lit) {
            f = f.label(r, "this literal");
        }
        let Some((ph, op, other, lit_left)) = parent else {
            return Some(f.hint("give the literal the type of the value it is used with (`1.0` is f32, `1u` u32, `1i` i32)"));
        };
        let (otext, oty) = (self.call(other), self.ty(other));
        let whole = self
            .t
            .text(self.cx.src, ph)
            .map_or(String::new(), |w| format!("`{w}` "));
        f.message = format!(
            "{whole}combines the literal `{text}` with `{otext}`, a `{oty}`: WGSL does not convert between number types automatically"
        );
        let sym = op_symbol(op);
        let int = text.trim_end_matches(".0").trim_end_matches('.');
        let is_float_lit = text.contains('.') || text.contains('e') || text.ends_with('f');
        let other_inner = self.t.inner(other);
        let other_is_int = other_inner
            .and_then(scalar_of)
            .is_some_and(|s| matches!(s.kind, ScalarKind::Uint | ScalarKind::Sint));
        if is_float_lit && other_is_int {
            let suffix = if oty.contains("u32") { "u" } else { "i" };
            let conv = format!("f32({otext})");
            let (a, b) = if lit_left {
                (text.clone(), conv)
            } else {
                (conv, text.clone())
            };
            f = f.hint(format!(
                "for a float result convert the other side: `{a} {sym} {b}`"
            ));
            if int.chars().all(|c| c.is_ascii_digit()) {
                let (a, b) = if lit_left {
                    (format!("{int}{suffix}"), otext)
                } else {
                    (otext, format!("{int}{suffix}"))
                };
                f = f.hint(format!(
                    "for integer arithmetic write an integer literal: `{a} {sym} {b}`"
                ));
            }
        }
        Some(f)
    }

    fn bad_math_args(
        &self,
        h: Handle<Expression>,
        fun: naga::MathFunction,
        index: u32,
    ) -> Option<Finding> {
        let Ok(&Expression::Math {
            arg,
            arg1,
            arg2,
            arg3,
            ..
        }) = self.owner.fun.expressions.try_get(h)
        else {
            return None;
        };
        let args: Vec<_> = [Some(arg), arg1, arg2, arg3]
            .into_iter()
            .flatten()
            .collect();
        let name = {
            let dbg = format!("{fun:?}");
            let mut c = dbg.chars();
            let name: String = c
                .next()
                .map_or(String::new(), |f| f.to_lowercase().chain(c).collect());
            // naga's SmoothStep is WGSL's smoothstep (the other names keep WGSL's camel case:
            // inverseSqrt, faceForward, countOneBits).
            if name == "smoothStep" {
                "smoothstep".to_string()
            } else {
                name
            }
        };
        let types: Vec<String> = args.iter().map(|&a| self.ty(a)).collect();
        let bad = args
            .get(index as usize)
            .map_or("an argument".into(), |&a| format!("`{}`", self.call(a)));
        let mut f = Finding::new(format!(
            "`{name}` is called with ({}): argument {} ({bad}) does not fit",
            types.join(", "),
            index + 1
        ));
        if let Some(r) = self.range(h) {
            f = f.label(r, "this call");
        }
        Some(f.hint(format!("`{name}`'s vector arguments must all have the same type, e.g. all `vec3<f32>`; convert or swizzle the odd one out")))
    }
}

/// `from`'s shape with the scalar `to`: vec2<u32> with f32 is vec2<f32>.
fn with_scalar(from: &TypeInner, to: naga::Scalar) -> TypeInner {
    match *from {
        TypeInner::Vector { size, .. } => TypeInner::Vector { size, scalar: to },
        TypeInner::Matrix { columns, rows, .. } => TypeInner::Matrix {
            columns,
            rows,
            scalar: to,
        },
        _ => TypeInner::Scalar(to),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_operator_has_a_symbol() {
        assert_eq!(op_symbol(BinaryOperator::GreaterEqual), ">=");
        assert_eq!(op_symbol(BinaryOperator::ShiftRight), ">>");
    }

    #[test]
    fn changes_only_the_scalar() {
        let v = TypeInner::Vector {
            size: naga::VectorSize::Bi,
            scalar: naga::Scalar::U32,
        };
        assert_eq!(
            with_scalar(&v, naga::Scalar::F32),
            TypeInner::Vector {
                size: naga::VectorSize::Bi,
                scalar: naga::Scalar::F32
            }
        );
    }
}
