//! What the student's Rust binds, read with syn: vertex buffer layouts (stride, attributes'
//! format, offset, shader_location) and bind group layout entries (binding, visibility, type),
//! with the group each layout takes in a pipeline layout.
//!
//! Only literals are read. A value computed at run time (a variable, a function call other than
//! `size_of::<T>()`) leaves that item `None` and the comparison skips it: guessing would turn a
//! correct submission into a false alarm.

use std::collections::HashMap;

use syn::visit::Visit;
use syn::{Expr, Lit, Member};

use super::{BindKind, Stage};

/// One vertex attribute.
#[derive(Debug, Clone, PartialEq)]
pub struct Attribute {
    pub location: u32,
    /// The `VertexFormat` variant, e.g. `Float32x3`.
    pub format: String,
    pub offset: Option<u64>,
    pub line: u32,
}

/// One `VertexBufferLayout { .. }` literal.
#[derive(Debug, Clone, PartialEq)]
pub struct VertexLayout {
    pub file: String,
    pub line: u32,
    pub stride: Option<u64>,
    /// The line of `array_stride:`, where a wrong literal stride is reported.
    pub stride_line: u32,
    /// The struct named in `size_of::<T>()`, when the stride is written that way.
    pub stride_struct: Option<String>,
    /// `None` when the attributes are not literals.
    pub attributes: Option<Vec<Attribute>>,
}

/// One `BindGroupLayoutEntry { .. }` literal.
#[derive(Debug, Clone, PartialEq)]
pub struct LayoutEntry {
    pub file: String,
    pub line: u32,
    /// The group its layout takes in a pipeline layout, when that can be told.
    pub group: Option<u32>,
    pub binding: Option<u32>,
    pub visibility: Option<Vec<Stage>>,
    pub kind: Option<BindKind>,
}

/// A `#[repr(C)]`-style struct: each field's name, offset and size.
pub type Fields = Vec<(String, u64, u64)>;

/// A struct whose size is known for sure: `#[repr(C)]` and every field's type understood.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StructSize {
    pub size: u64,
    pub align: u64,
}

/// Everything read from the Rust files.
#[derive(Debug, Default)]
pub struct RustSide {
    pub vertex_layouts: Vec<VertexLayout>,
    pub entries: Vec<LayoutEntry>,
    /// Structs whose layout is known.
    pub structs: HashMap<String, Fields>,
    /// Structs whose size is known for sure (`#[repr(C)]`, every field understood).
    pub sizes: HashMap<String, StructSize>,
    /// The element types of `const`/`static` slices and arrays (`const VERTICES: &[Vertex]`):
    /// the vertex struct, when a literal stride does not name it.
    pub array_elements: Vec<String>,
}

impl RustSide {
    /// See [`read`].
    pub fn read(files: &[(String, String)]) -> RustSide {
        read(files)
    }

    /// [`RustSide::read`] of a submission's `.rs` files: what the interface check and the
    /// engine's wgpu-error rules both read.
    pub fn of_submission(files: &[crate::submission::SourceFile]) -> RustSide {
        let rust: Vec<(String, String)> = files
            .iter()
            .filter(|f| f.relative.ends_with(".rs"))
            .map(|f| {
                (
                    f.display.clone(),
                    String::from_utf8_lossy(&f.bytes).into_owned(),
                )
            })
            .collect();
        read(&rust)
    }
}

/// Reads every Rust file given as `(display path, text)`; files that do not parse are skipped
/// (the build check reports them).
pub fn read(files: &[(String, String)]) -> RustSide {
    let mut side = RustSide::default();
    for (path, text) in files {
        let Ok(file) = syn::parse_file(text) else {
            continue;
        };
        let mut c = Collector {
            path: path.clone(),
            consts: HashMap::new(),
            current_let: None,
            descriptors: Vec::new(),
            pipeline_layouts: Vec::new(),
            layouts: Vec::new(),
            raw_structs: Vec::new(),
            array_elements: Vec::new(),
        };
        // Constants first, so that `attributes: &Self::ATTRIBS` resolves wherever it is used.
        ConstFinder(&mut c.consts).visit_file(&file);
        c.visit_file(&file);
        for (name, fields, repr_c) in &c.raw_structs {
            if let Some((f, sized)) = struct_fields(fields, &side.sizes) {
                side.structs.insert(name.clone(), f);
                // Without #[repr(C)] Rust may reorder and pad fields as it likes: no size.
                if *repr_c {
                    side.sizes.insert(name.clone(), sized);
                }
            }
        }
        side.array_elements.extend(c.array_elements);
        side.vertex_layouts.extend(c.layouts);
        // A layout's group: its position in the `bind_group_layouts` that names it; with one
        // descriptor and pipeline layouts that list one layout each, group 0.
        let single = c.descriptors.len() == 1
            && !c.pipeline_layouts.is_empty()
            && c.pipeline_layouts.iter().all(|p| p.len() == 1);
        for (name, entries) in c.descriptors {
            let group = name
                .as_ref()
                .and_then(|n| {
                    c.pipeline_layouts
                        .iter()
                        .find_map(|p| p.iter().position(|m| m.as_deref() == Some(n)))
                })
                .map(|i| i as u32)
                .or(single.then_some(0));
            side.entries.extend(entries.into_iter().map(|mut e| {
                e.group = group;
                e
            }));
        }
    }
    side
}

struct ConstFinder<'a>(&'a mut HashMap<String, Expr>);

impl<'ast> Visit<'ast> for ConstFinder<'_> {
    fn visit_item_const(&mut self, i: &'ast syn::ItemConst) {
        self.0.insert(i.ident.to_string(), (*i.expr).clone());
    }
    fn visit_impl_item_const(&mut self, i: &'ast syn::ImplItemConst) {
        self.0.insert(i.ident.to_string(), i.expr.clone());
    }
}

struct Collector {
    path: String,
    consts: HashMap<String, Expr>,
    current_let: Option<String>,
    /// Each BindGroupLayoutDescriptor: the variable or field it is stored in, and its entries.
    descriptors: Vec<(Option<String>, Vec<LayoutEntry>)>,
    /// Each `bind_group_layouts: &[..]`: the names it lists, in group order.
    pipeline_layouts: Vec<Vec<Option<String>>>,
    layouts: Vec<VertexLayout>,
    /// Each struct's fields and whether it is `#[repr(C)]`.
    raw_structs: Vec<(String, syn::Fields, bool)>,
    array_elements: Vec<String>,
}

fn last_ident(path: &syn::Path) -> String {
    path.segments
        .last()
        .map(|s| s.ident.to_string())
        .unwrap_or_default()
}

fn field<'a>(s: &'a syn::ExprStruct, name: &str) -> Option<&'a syn::FieldValue> {
    s.fields
        .iter()
        .find(|f| matches!(&f.member, Member::Named(i) if i == name))
}

fn line_of(f: &syn::FieldValue) -> u32 {
    match &f.member {
        Member::Named(i) => i.span().start().line as u32,
        Member::Unnamed(_) => 0,
    }
}

/// `&x`, `(x)`, `x as u64` all read as `x`.
fn strip(e: &Expr) -> &Expr {
    match e {
        Expr::Reference(r) => strip(&r.expr),
        Expr::Paren(p) => strip(&p.expr),
        Expr::Group(g) => strip(&g.expr),
        Expr::Cast(c) => strip(&c.expr),
        other => other,
    }
}

fn int(e: &Expr) -> Option<u64> {
    match strip(e) {
        Expr::Lit(syn::ExprLit {
            lit: Lit::Int(i), ..
        }) => i.base10_parse().ok(),
        _ => None,
    }
}

fn path_name(e: &Expr) -> Option<String> {
    match strip(e) {
        Expr::Path(p) => Some(last_ident(&p.path)),
        _ => None,
    }
}

/// The `T` of `std::mem::size_of::<T>()`, when it is a plain type name.
fn size_of_struct(e: &Expr) -> Option<String> {
    let Expr::Call(call) = strip(e) else {
        return None;
    };
    let Expr::Path(p) = &*call.func else {
        return None;
    };
    let seg = p.path.segments.last()?;
    if seg.ident != "size_of" {
        return None;
    }
    let syn::PathArguments::AngleBracketed(args) = &seg.arguments else {
        return None;
    };
    match args.args.first()? {
        syn::GenericArgument::Type(syn::Type::Path(t)) => Some(last_ident(&t.path)),
        _ => None,
    }
}

impl Collector {
    fn resolve<'a>(&'a self, e: &'a Expr) -> &'a Expr {
        match strip(e) {
            Expr::Path(p) => self
                .consts
                .get(&last_ident(&p.path))
                .map(strip)
                .unwrap_or(strip(e)),
            other => other,
        }
    }

    fn attributes(&self, e: &Expr) -> Option<Vec<Attribute>> {
        match self.resolve(e) {
            Expr::Array(a) => a
                .elems
                .iter()
                .map(|el| {
                    let Expr::Struct(s) = strip(el) else {
                        return None;
                    };
                    let loc = field(s, "shader_location")?;
                    Some(Attribute {
                        location: int(&loc.expr)? as u32,
                        format: path_name(&field(s, "format")?.expr)?,
                        offset: field(s, "offset").and_then(|f| int(&f.expr)),
                        line: line_of(loc),
                    })
                })
                .collect(),
            Expr::Macro(m) if last_ident(&m.mac.path) == "vertex_attr_array" => attr_array(&m.mac),
            _ => None,
        }
    }

    fn entry(&self, e: &Expr) -> Option<LayoutEntry> {
        let Expr::Struct(s) = strip(e) else {
            return None;
        };
        if last_ident(&s.path) != "BindGroupLayoutEntry" {
            return None;
        }
        let binding = field(s, "binding")?;
        Some(LayoutEntry {
            file: self.path.clone(),
            line: line_of(binding),
            group: None,
            binding: int(&binding.expr).map(|b| b as u32),
            visibility: field(s, "visibility").and_then(|f| stages(&f.expr)),
            kind: field(s, "ty").and_then(|f| binding_kind(&f.expr)),
        })
    }
}

/// `wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3]`: offsets follow one another.
fn attr_array(mac: &syn::Macro) -> Option<Vec<Attribute>> {
    use syn::parse::Parser;
    let parser = syn::punctuated::Punctuated::<(syn::LitInt, syn::Ident), syn::Token![,]>::parse_terminated_with;
    let items = (|input: syn::parse::ParseStream| {
        parser(input, |i| {
            let l: syn::LitInt = i.parse()?;
            i.parse::<syn::Token![=>]>()?;
            let f: syn::Ident = i.parse()?;
            Ok((l, f))
        })
    })
    .parse2(mac.tokens.clone())
    .ok()?;
    let mut offset = 0;
    let mut out = Vec::new();
    for (l, f) in items {
        let format = f.to_string();
        out.push(Attribute {
            location: l.base10_parse().ok()?,
            offset: Some(offset),
            line: l.span().start().line as u32,
            format: format.clone(),
        });
        offset += super::formats::format(&format)?.2;
    }
    Some(out)
}

/// `ShaderStages::VERTEX | ShaderStages::FRAGMENT`, `VERTEX_FRAGMENT`, `all()`.
fn stages(e: &Expr) -> Option<Vec<Stage>> {
    match strip(e) {
        Expr::Binary(b) if matches!(b.op, syn::BinOp::BitOr(_)) => {
            let mut s = stages(&b.left)?;
            s.extend(stages(&b.right)?);
            Some(s)
        }
        Expr::Path(p) => match last_ident(&p.path).as_str() {
            "VERTEX" => Some(vec![Stage::Vertex]),
            "FRAGMENT" => Some(vec![Stage::Fragment]),
            "COMPUTE" => Some(vec![Stage::Compute]),
            "VERTEX_FRAGMENT" => Some(vec![Stage::Vertex, Stage::Fragment]),
            "NONE" => Some(vec![]),
            _ => None,
        },
        Expr::Call(c) => match path_name(&c.func).as_deref() {
            Some("all") => Some(vec![Stage::Vertex, Stage::Fragment, Stage::Compute]),
            _ => None,
        },
        _ => None,
    }
}

/// `BindingType::Buffer { ty: BufferBindingType::Uniform, .. }` and the others.
fn binding_kind(e: &Expr) -> Option<BindKind> {
    match strip(e) {
        Expr::Struct(s) => match last_ident(&s.path).as_str() {
            "Buffer" => match strip(&field(s, "ty")?.expr) {
                Expr::Path(p) if last_ident(&p.path) == "Uniform" => Some(BindKind::Uniform),
                Expr::Struct(t) if last_ident(&t.path) == "Storage" => {
                    match strip(&field(t, "read_only")?.expr) {
                        Expr::Lit(syn::ExprLit {
                            lit: Lit::Bool(b), ..
                        }) => Some(BindKind::Storage { read_only: b.value }),
                        _ => None,
                    }
                }
                _ => None,
            },
            "Texture" => Some(BindKind::Texture),
            "StorageTexture" => Some(BindKind::StorageTexture),
            _ => None,
        },
        Expr::Call(c) if path_name(&c.func).as_deref() == Some("Sampler") => {
            Some(BindKind::Sampler)
        }
        _ => None,
    }
}

/// A struct's fields with their `#[repr(C)]` offsets, and its size and alignment: each field
/// starts at the next multiple of its alignment, and the size is rounded up to the largest
/// alignment (what `std::mem::size_of` gives for `#[repr(C)]`). `None` as soon as one field's
/// type is not understood: a guessed size would turn a right stride into a false alarm.
fn struct_fields(
    fields: &syn::Fields,
    known: &HashMap<String, StructSize>,
) -> Option<(Fields, StructSize)> {
    fn layout(t: &syn::Type, known: &HashMap<String, StructSize>) -> Option<StructSize> {
        match t {
            syn::Type::Path(p) => {
                let (size, align) = match last_ident(&p.path).as_str() {
                    "f32" | "u32" | "i32" => (4, 4),
                    "f64" | "u64" | "i64" => (8, 8),
                    "u16" | "i16" => (2, 2),
                    "u8" | "i8" => (1, 1),
                    other => return known.get(other).copied(),
                };
                Some(StructSize { size, align })
            }
            syn::Type::Array(a) => {
                let elem = layout(&a.elem, known)?;
                Some(StructSize {
                    size: elem.size * int(&a.len)?,
                    align: elem.align,
                })
            }
            _ => None,
        }
    }
    let mut offset: u64 = 0;
    let mut align: u64 = 1;
    let mut out = Vec::new();
    for f in fields {
        let l = layout(&f.ty, known)?;
        offset = offset.next_multiple_of(l.align);
        out.push((f.ident.as_ref()?.to_string(), offset, l.size));
        offset += l.size;
        align = align.max(l.align);
    }
    let size = offset.next_multiple_of(align);
    Some((out, StructSize { size, align }))
}

/// `#[repr(C)]` (alone or with others, `#[repr(C, align(16))]` excepted: that changes the size).
fn is_repr_c(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        if !a.path().is_ident("repr") {
            return false;
        }
        let mut c = false;
        let mut other = false;
        let _ = a.parse_nested_meta(|m| {
            if m.path.is_ident("C") {
                c = true;
            } else {
                other = true;
                // Skip `align(16)`'s argument so the rest still parses.
                if m.input.peek(syn::token::Paren) {
                    let _ = m.input.parse::<proc_macro2::Group>();
                }
            }
            Ok(())
        });
        c && !other
    })
}

/// `&[T]`, `[T; N]`, `&[T; N]`: `T`, when it is a plain type name.
fn element_of(t: &syn::Type) -> Option<String> {
    match t {
        syn::Type::Reference(r) => element_of(&r.elem),
        syn::Type::Slice(s) => match &*s.elem {
            syn::Type::Path(p) => Some(last_ident(&p.path)),
            _ => None,
        },
        syn::Type::Array(a) => match &*a.elem {
            syn::Type::Path(p) => Some(last_ident(&p.path)),
            _ => None,
        },
        _ => None,
    }
}

impl<'ast> Visit<'ast> for Collector {
    fn visit_item_struct(&mut self, i: &'ast syn::ItemStruct) {
        self.raw_structs
            .push((i.ident.to_string(), i.fields.clone(), is_repr_c(&i.attrs)));
        syn::visit::visit_item_struct(self, i);
    }

    fn visit_item_const(&mut self, i: &'ast syn::ItemConst) {
        self.array_elements.extend(element_of(&i.ty));
        syn::visit::visit_item_const(self, i);
    }

    fn visit_item_static(&mut self, i: &'ast syn::ItemStatic) {
        self.array_elements.extend(element_of(&i.ty));
        syn::visit::visit_item_static(self, i);
    }

    fn visit_local(&mut self, l: &'ast syn::Local) {
        let saved = self.current_let.take();
        if let syn::Pat::Ident(p) = &l.pat {
            self.current_let = Some(p.ident.to_string());
        }
        syn::visit::visit_local(self, l);
        self.current_let = saved;
    }

    fn visit_expr_struct(&mut self, s: &'ast syn::ExprStruct) {
        match last_ident(&s.path).as_str() {
            "VertexBufferLayout" => {
                let stride = field(s, "array_stride");
                let attributes = field(s, "attributes").and_then(|f| self.attributes(&f.expr));
                self.layouts.push(VertexLayout {
                    file: self.path.clone(),
                    line: last_segment_line(&s.path),
                    stride: stride.and_then(|f| int(&f.expr)),
                    stride_line: stride.map_or(0, line_of),
                    stride_struct: stride.and_then(|f| size_of_struct(&f.expr)),
                    attributes,
                });
            }
            "BindGroupLayoutDescriptor" => {
                let entries = field(s, "entries")
                    .map(|f| match self.resolve(&f.expr) {
                        Expr::Array(a) => a.elems.iter().filter_map(|e| self.entry(e)).collect(),
                        _ => Vec::new(),
                    })
                    .unwrap_or_default();
                self.descriptors.push((self.current_let.clone(), entries));
            }
            "PipelineLayoutDescriptor" => {
                if let Some(f) = field(s, "bind_group_layouts") {
                    if let Expr::Array(a) = strip(&f.expr) {
                        self.pipeline_layouts.push(
                            a.elems
                                .iter()
                                .map(|e| match strip(e) {
                                    Expr::Path(p) => Some(last_ident(&p.path)),
                                    Expr::Field(fe) => match &fe.member {
                                        Member::Named(i) => Some(i.to_string()),
                                        _ => None,
                                    },
                                    _ => None,
                                })
                                .collect(),
                        );
                    }
                }
            }
            _ => {}
        }
        // A field initialised by a call (`bind_group_layout: device.create_...(..)`) names the
        // layout as a `let` would.
        for f in &s.fields {
            let saved = self.current_let.clone();
            if let Member::Named(i) = &f.member {
                if matches!(strip(&f.expr), Expr::MethodCall(_) | Expr::Call(_)) {
                    self.current_let = Some(i.to_string());
                }
            }
            self.visit_expr(&f.expr);
            self.current_let = saved;
        }
        if let Some(rest) = &s.rest {
            self.visit_expr(rest);
        }
    }
}

fn last_segment_line(path: &syn::Path) -> u32 {
    path.segments
        .last()
        .map(|s| s.ident.span().start().line as u32)
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn side(src: &str) -> RustSide {
        read(&[("src/main.rs".to_string(), src.to_string())])
    }

    #[test]
    fn reads_the_course_s_vertex_layout_and_struct() {
        // Without the solution markers, as a submission made from the solution reads.
        let s = side(&crate::markers::strip(
            &std::fs::read_to_string(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../solutions/ex2/src/main.rs"
            ))
            .unwrap(),
        ));
        assert_eq!(s.vertex_layouts.len(), 1);
        let l = &s.vertex_layouts[0];
        assert_eq!(l.stride_struct.as_deref(), Some("Vertex"));
        let a = l.attributes.as_ref().unwrap();
        assert_eq!(
            (a[1].location, a[1].format.as_str(), a[1].offset, a[1].line),
            (1, "Float32x3", Some(12), 37)
        );
        assert_eq!(
            s.structs["Vertex"],
            vec![
                ("position".to_string(), 0, 12),
                ("color".to_string(), 12, 12)
            ]
        );
    }

    #[test]
    fn reads_bind_group_layouts_with_their_group() {
        let s = side(
            &std::fs::read_to_string(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../solutions/ex4/src/main.rs"
            ))
            .unwrap(),
        );
        let kinds: Vec<_> = s
            .entries
            .iter()
            .map(|e| (e.group, e.binding, e.kind))
            .collect();
        assert_eq!(
            kinds,
            [
                (Some(0), Some(0), Some(BindKind::Texture)),
                (Some(0), Some(1), Some(BindKind::Sampler))
            ]
        );
        assert_eq!(s.entries[0].visibility, Some(vec![Stage::Fragment]));
    }

    #[test]
    fn macro_attributes_and_constants_resolve_and_non_literals_are_skipped() {
        let s = side(
            "impl V { const ATTRIBS: [wgpu::VertexAttribute; 2] = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x2];
             fn layout() -> wgpu::VertexBufferLayout<'static> {
                 wgpu::VertexBufferLayout { array_stride: 20, step_mode: wgpu::VertexStepMode::Vertex, attributes: &Self::ATTRIBS }
             }
             fn other(n: u64) -> wgpu::VertexBufferLayout<'static> {
                 wgpu::VertexBufferLayout { array_stride: n, step_mode: wgpu::VertexStepMode::Vertex, attributes: make() }
             } }",
        );
        let a = s.vertex_layouts[0].attributes.as_ref().unwrap();
        assert_eq!((a[1].location, a[1].offset), (1, Some(12)));
        assert_eq!(s.vertex_layouts[0].stride, Some(20));
        assert_eq!(s.vertex_layouts[1].stride, None);
        assert_eq!(s.vertex_layouts[1].attributes, None);
    }
}
