//! Statement-level errors in a function: a `return` or an assignment of the wrong type, a
//! write to a read-only buffer, a non-`bool` condition, a call with the wrong arguments.

use naga::valid::CallError;
use naga::{AddressSpace, Expression, Handle, ScalarKind, Statement, StorageAccess, TypeInner};

use super::function_errors::Fx;
use super::render::Finding;
use super::types::{conversion, handle_name, pointee_name, scalar_of};

impl Fx<'_> {
    pub(super) fn bad_return(&self, value: Option<Handle<Expression>>) -> Option<Finding> {
        let m = self.cx.module;
        let who = self.owner.describe();
        let want = self.owner.fun.result.as_ref().map(|r| r.ty);
        let stmt = self.statement(&|s| matches!(*s, Statement::Return { value: v } if v == value));
        match (want, value) {
            (Some(want), Some(v)) => {
                let (wn, gn) = (handle_name(m, want), self.ty(v));
                let text = stmt
                    .as_ref()
                    .and_then(|r| self.cx.src.get(r.clone()))
                    .map(|s| {
                        s.trim()
                            .trim_start_matches("return")
                            .trim_end_matches(';')
                            .trim()
                            .to_string()
                    })
                    .filter(|s| !s.is_empty())
                    .unwrap_or_else(|| self.call(v));
                let mut f = Finding::new(format!(
                    "{who} must return a `{wn}`, but this `return` gives a `{gn}`"
                ));
                if let Some(r) = stmt.or_else(|| self.range(v)) {
                    f = f.label(r, format!("this is a `{gn}`"));
                }
                let to = &m.types[want].inner;
                let conv = conversion(m, &text, self.t.inner(v), to);
                Some(f.hint(format!("return a `{wn}`: `return {conv};`")))
            }
            (None, Some(v)) => {
                let mut f = Finding::new(format!(
                    "{who} returns a value, but its signature has no return type"
                ));
                if let Some(r) = stmt {
                    f = f.label(r, "returns a value");
                }
                Some(f.hint(format!(
                    "add `-> {}` after the parameter list, or `return;` without a value",
                    self.ty(v)
                )))
            }
            (Some(want), None) => {
                let wn = handle_name(m, want);
                let mut f = Finding::new(format!(
                    "{who} must return a `{wn}`, but it can reach its end (or a `return;`) without returning one"
                ));
                if let Some(r) = stmt.or_else(|| self.cx.fn_name_range(self.owner.name)) {
                    f = f.label(r, format!("must return a `{wn}`"));
                }
                Some(f.hint(format!("end {who} with `return` and a `{wn}` value")))
            }
            (None, None) => None,
        }
    }

    pub(super) fn bad_store(
        &self,
        pointer: Handle<Expression>,
        value: Handle<Expression>,
    ) -> Option<Finding> {
        let m = self.cx.module;
        let target = self
            .t
            .text(self.cx.src, pointer)
            .unwrap_or("the variable")
            .to_string();
        let want = self.t.inner(pointer).map(|p| pointee_name(m, p))?;
        let got = self.ty(value);
        let stmt = self.statement(&|s| matches!(*s, Statement::Store { pointer: p, value: v } if p == pointer && v == value));
        let rhs = stmt
            .as_ref()
            .and_then(|r| self.cx.src.get(r.clone()))
            .and_then(|s| {
                s.split_once('=')
                    .map(|(_, v)| v.trim().trim_end_matches(';').trim().to_string())
            })
            .unwrap_or_else(|| self.call(value));
        let mut f = Finding::new(format!(
            "`{target}` holds a `{want}`, but the value assigned to it is a `{got}`"
        ));
        if let Some(r) = stmt.or_else(|| self.range(pointer)) {
            f = f.label(r, format!("a `{got}` stored into a `{want}`"));
        }
        let to = match self.t.inner(pointer)? {
            TypeInner::Pointer { base, .. } => m.types[*base].inner.clone(),
            TypeInner::ValuePointer {
                size: Some(size),
                scalar,
                ..
            } => TypeInner::Vector {
                size: *size,
                scalar: *scalar,
            },
            TypeInner::ValuePointer {
                size: None, scalar, ..
            } => TypeInner::Scalar(*scalar),
            other => other.clone(),
        };
        let conv = conversion(m, &rhs, self.t.inner(value), &to);
        Some(f.hint(format!("assign a `{want}`: `{target} = {conv};`")))
    }

    pub(super) fn read_only_store(&self, pointer: Handle<Expression>) -> Option<Finding> {
        let mut root = pointer;
        let gv = loop {
            match *self.owner.fun.expressions.try_get(root).ok()? {
                Expression::Access { base, .. } | Expression::AccessIndex { base, .. } => {
                    root = base
                }
                Expression::GlobalVariable(gv) => {
                    break self.cx.module.global_variables.try_get(gv).ok()?
                }
                _ => return None,
            }
        };
        let name = gv.name.as_deref().unwrap_or("this buffer");
        let target = self.t.text(self.cx.src, pointer).unwrap_or(name);
        let f = match gv.space {
            AddressSpace::Storage { access } if !access.contains(StorageAccess::STORE) => Finding::new(format!(
                "`{target}` cannot be written: `{name}` is a read-only storage buffer (`var<storage, read>`, which is also what `var<storage>` means)"
            ))
            .hint(format!("declare it `var<storage, read_write> {name}: ...;` and make its Rust bind group layout entry `read_only: false`")),
            AddressSpace::Uniform => Finding::new(format!("`{target}` cannot be written: `{name}` is a uniform, and shaders only read uniforms"))
                .hint("update a uniform from Rust with `queue.write_buffer`; for data the shader itself writes, use `var<storage, read_write>`"),
            _ => return None,
        };
        Some(match self.range(pointer) {
            Some(r) => f.label(r, "written here"),
            None => f,
        })
    }

    pub(super) fn non_bool_if(&self, cond: Handle<Expression>) -> Option<Finding> {
        let (text, ty) = (self.call(cond), self.ty(cond));
        let zero = match self.t.inner(cond).and_then(scalar_of).map(|s| s.kind) {
            Some(ScalarKind::Uint) => "0u",
            Some(ScalarKind::Sint) => "0i",
            _ => "0.0",
        };
        let stmt =
            self.statement(&|s| matches!(*s, Statement::If { condition, .. } if condition == cond));
        let mut f = Finding::new(format!(
            "the `if` condition `{text}` is a `{ty}`, but WGSL needs a `bool`"
        ));
        if let Some(r) = stmt.or_else(|| self.range(cond)) {
            f = f.label(r, format!("`{text}` is a `{ty}`"));
        }
        Some(f.hint(format!(
            "compare it: `if {text} > {zero} {{`; WGSL does not treat numbers as true or false"
        )))
    }

    pub(super) fn bad_call(
        &self,
        function: Handle<naga::Function>,
        err: &CallError,
    ) -> Option<Finding> {
        let callee = self.cx.module.functions.try_get(function).ok()?;
        let name = callee.name.as_deref().unwrap_or("the function");
        let at = self
            .cx
            .spans
            .iter()
            .find(|(_, l)| l == "invalid function call")
            .map(|(r, _)| r.clone());
        let f = match *err {
            CallError::ArgumentCount { required, seen } => Finding::new(format!(
                "`{name}` takes {required} argument{}, but this call passes {seen}",
                if required == 1 { "" } else { "s" }
            ))
            .hint(format!(
                "pass exactly {required}, in the order of `fn {name}`'s parameters"
            )),
            CallError::ArgumentType {
                index,
                required,
                seen_expression,
            } => {
                let want = handle_name(self.cx.module, required);
                let text = self.call(seen_expression);
                let conv = conversion(
                    self.cx.module,
                    &text,
                    self.t.inner(seen_expression),
                    &self.cx.module.types[required].inner,
                );
                Finding::new(format!(
                    "argument {} of `{name}` must be a `{want}`, but `{text}` is a `{}`",
                    index + 1,
                    self.ty(seen_expression)
                ))
                .hint(format!("convert it: `{conv}`"))
            }
            _ => return None,
        };
        Some(match at {
            Some(r) => f.label(r, "this call"),
            None => f,
        })
    }
}
