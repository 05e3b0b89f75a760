//! One rule per wgpu mistake of the course: recognise wgpu 24's wording, say it in the course's
//! words, and hint at the Rust to change. Rules are tried in order; the first match wins.

use super::{where_, Parsed, VertexFacts};
use crate::report::Diagnosis;

/// What a rule produces: code, message, hints.
pub type Explained = (Diagnosis, String, Vec<String>);

/// The text between `before` and the next `after` in `line`.
fn between<'a>(line: &'a str, before: &str, after: &str) -> Option<&'a str> {
    let start = line.find(before)? + before.len();
    let rest = &line[start..];
    Some(rest.find(after).map_or(rest, |end| &rest[..end]))
}

/// The first number after `before` in `line`.
fn number_after(line: &str, before: &str) -> Option<u64> {
    let start = line.find(before)? + before.len();
    let digits: String = line[start..]
        .trim_start()
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}

/// `ShaderStages(VERTEX)` in "Error matching ShaderStages(VERTEX) shader requirements".
fn stage(p: &Parsed) -> String {
    p.line("Error matching ShaderStages(")
        .and_then(|l| between(l, "ShaderStages(", ")"))
        .map(|s| s.to_lowercase().replace(" | ", " and "))
        .unwrap_or_else(|| "a".to_string())
}

/// "The vertex shader", or "A shader" when wgpu does not say which stage.
fn the_stage(p: &Parsed) -> String {
    match stage(p).as_str() {
        "a" => "A shader".to_string(),
        s => format!("The {s} shader"),
    }
}

/// `@group(G) @binding(B)` from "ResourceBinding { group: G, binding: B }".
fn resource(p: &Parsed) -> Option<(u64, u64)> {
    let line = p.line("ResourceBinding {")?;
    Some((
        number_after(line, "group:")?,
        number_after(line, "binding:")?,
    ))
}

fn binding_words(p: &Parsed) -> String {
    match resource(p) {
        Some((g, b)) => format!("`@group({g}) @binding({b})`"),
        None => "a binding".to_string(),
    }
}

/// "with 'Uniform Buffer' label" as `'Uniform Buffer'`, or "an unlabelled one".
fn object_label(line: &str, kind: &str) -> String {
    match between(line, &format!("{kind} with '"), "' label") {
        Some(l) if !l.is_empty() => format!("the {} '{l}'", kind.to_lowercase()),
        _ => format!("a {} without a label", kind.to_lowercase()),
    }
}

/// Every rule, in order.
pub fn explain(p: &Parsed, facts: &VertexFacts) -> Option<Explained> {
    let cause = p.cause();
    if cause == "Command encoder is invalid"
        || (cause.starts_with("CommandBuffer with") && cause.ends_with("is invalid"))
    {
        return Some((
            Diagnosis::FollowOn,
            "A command buffer was rejected because an earlier call recorded into it failed".into(),
            vec!["Fix the first wgpu error: this one only follows from it.".into()],
        ));
    }
    // "RenderPipeline with 'Triangle Pipeline' label is invalid": the call that made it failed.
    if cause.ends_with("label is invalid") {
        return Some((
            Diagnosis::FollowOn,
            format!(
                "{} was used, but the call that made it failed",
                cause.trim_end_matches(" is invalid")
            ),
            vec!["Fix the first wgpu error: this one only follows from it.".into()],
        ));
    }
    if let Some(name) = p
        .line("Unable to find entry point")
        .and_then(|l| between(l, "entry point '", "'"))
    {
        return Some((
            Diagnosis::EntryPointNotFound,
            format!("The pipeline asks for the entry point `{name}`, which the shader does not have"),
            vec![format!(
                "entry_point: Some(\"...\") in {} must name a `@{} fn` of the WGSL exactly, spelling and case included.",
                where_(p),
                stage(p)
            )],
        ));
    }
    if p.mentions("Binding is missing from the pipeline layout") {
        let (g, b) = resource(p).unwrap_or((0, 0));
        return Some((
            Diagnosis::BindingMissingFromLayout,
            format!(
                "{} uses `@group({g}) @binding({b})`, but the pipeline layout has no such binding",
                the_stage(p)
            ),
            vec![
                format!("Create a BindGroupLayout with an entry `binding: {b}` and put it at index {g} of bind_group_layouts in the PipelineLayoutDescriptor."),
                "An empty `bind_group_layouts: &[]` is right only for a shader without @group/@binding variables.".into(),
            ],
        ));
    }
    if let Some(line) = p.line("doesn't match the shader") {
        let (layout, shader) = (
            between(line, "class ", " doesn't").unwrap_or("?"),
            line.rsplit("the shader ").next().unwrap_or("?"),
        );
        return Some((
            Diagnosis::BindingTypeMismatch,
            format!(
                "{} is {} in the WGSL, but its layout entry declares {}",
                binding_words(p),
                wgsl_space(shader),
                layout_space(layout)
            ),
            vec!["Make the BindGroupLayoutEntry's ty match the WGSL: var<uniform> is BufferBindingType::Uniform, var<storage, read> is Storage { read_only: true }, var<storage, read_write> is Storage { read_only: false }.".into()],
        ));
    }
    if p.mentions("Visibility flags don't include the shader stage") {
        let stage = stage(p);
        return Some((
            Diagnosis::BindingVisibility,
            format!(
                "{} is used by the {stage} shader, but its layout entry is not visible to the {stage} stage",
                binding_words(p)
            ),
            vec![format!(
                "Set `visibility: wgpu::ShaderStages::{}` (or VERTEX_FRAGMENT when both stages use it) on that BindGroupLayoutEntry.",
                stage.to_uppercase().replace(" AND ", " | wgpu::ShaderStages::")
            )],
        ));
    }
    if p.mentions("Input is not provided by the earlier stage in the pipeline") {
        let line = p.line("Location[").unwrap_or("");
        let location = number_after(line, "Location[").unwrap_or(0);
        let ty = between(line, "] ", " ").unwrap_or("a value");
        let (missing, fix) = if stage(p) == "vertex" {
            (
                "the vertex buffer layout has no attribute for it",
                format!("Add `wgpu::VertexAttribute {{ format: wgpu::VertexFormat::{ty}, offset: ..., shader_location: {location} }}` to the attributes of the VertexBufferLayout (its offset is the byte offset of that field in the Vertex struct)."),
            )
        } else {
            (
                "the vertex shader does not output it",
                format!("Give the vertex shader's output struct a field `@location({location})` of the same type as the fragment shader's input."),
            )
        };
        return Some((
            Diagnosis::ShaderInputNotProvided,
            format!(
                "The {} shader reads `@location({location})`, but {missing}",
                stage(p)
            ),
            vec![fix],
        ));
    }
    if let Some(line) = p.line("Vertex attribute at location") {
        let location = number_after(line, "location").unwrap_or(0);
        let end = number_after(line, "stride").unwrap_or(0);
        let limit = number_after(line, "limit").unwrap_or(0);
        // wgpu says where the attribute ends, not whether its offset, its format or the stride
        // is wrong: an offset of 16 for a colour at byte 12 ends past a right stride of 24.
        // The message names what is known and blames none of the three.
        let which = facts
            .attributes
            .iter()
            .find(|(l, o, s)| u64::from(*l) == location && o + s == end)
            .map(|(_, o, s)| {
                format!("The attribute for `@location({location})` at offset {o} of {s} bytes")
            })
            .unwrap_or_else(|| format!("The vertex attribute for `@location({location})`"));
        return Some((
            Diagnosis::VertexStrideTooSmall,
            format!("{which} ends at byte {end}, past the array_stride of {limit}: its offset or format is off, or the stride is too small"),
            vec![
                "An attribute's offset is the sum of the sizes of the fields before it in the Vertex struct (a [f32; 3] is 12 bytes), and its format is that field's type (Float32x3 for a [f32; 3]).".into(),
                "array_stride is the size of one whole vertex: std::mem::size_of::<Vertex>() as u64.".into(),
            ],
        ));
    }
    if let Some(line) = p.line("Incompatible color attachments") {
        let pass = between(line, "textures with formats [Some(", ")]").unwrap_or("?");
        let pipeline = between(line, "attachments with formats [Some(", ")]").unwrap_or("?");
        return Some((
            Diagnosis::TargetFormatMismatch,
            format!("The pipeline was built for {pipeline} targets, but the pass draws into a {pass} target"),
            vec!["Use the target's own format in the pipeline: `targets: &[Some(wgpu::ColorTargetState { format: target.format, .. })]`.".into()],
        ));
    }
    if let Some(line) = p.line("expects a BindGroup to be set at index") {
        let index = number_after(line, "at index").unwrap_or(0);
        return Some((
            Diagnosis::BindGroupNotSet,
            format!("The pipeline's layout has a bind group at index {index}, but none was set before the draw"),
            // The field is the student's to name (the course's is `time_bind_group`): the hint
            // names none (student trial: `&self.bind_group` is no field of theirs).
            vec![format!("Call pass.set_bind_group({index}, ..., &[]) with the bind group you made for that layout, after set_pipeline and before draw.")],
        ));
    }
    if p.mentions("is not compatible with the corresponding BindGroupLayout") {
        let index = p
            .line("at index")
            .and_then(|l| number_after(l, "at index"))
            .unwrap_or(0);
        let detail = p
            .causes
            .iter()
            .skip_while(|c| !c.contains("is not compatible"))
            .nth(1)
            .cloned();
        let mut hints = vec![format!("Create the bind group at index {index} from the same BindGroupLayout you list in the pipeline layout (or from pipeline.get_bind_group_layout({index})).")];
        if let Some(d) = detail {
            hints.push(format!("The two layouts differ: {d}."));
        }
        return Some((
            Diagnosis::BindGroupLayoutMismatch,
            format!("The bind group set at index {index} was made from a layout that does not match the pipeline's"),
            hints,
        ));
    }
    if let Some(line) = p.line("Buffer is bound with size") {
        let size = number_after(line, "with size").unwrap_or(0);
        let wanted = number_after(line, "shader expects").unwrap_or(0);
        let group = between(line, "group[", "]").unwrap_or("?");
        return Some((
            Diagnosis::BufferTooSmall,
            format!("The buffer bound at `@group({group})` is {size} bytes, but the shader's type needs {wanted}"),
            // Either side can be the slip, and the hints name no type of the student's (they
            // named `Uniforms`, which ex3 has none of: student trial).
            vec![
                format!(
                    "If the shader's type is not the value the Rust writes ({size} bytes), declare the binding with that value's type in the WGSL{}.",
                    if size == 4 { " (4 bytes is one `f32`)" } else { "" }
                ),
                format!("If the shader's type is right, create the buffer with {wanted} bytes: std::mem::size_of of the #[repr(C)] Rust type you write into it. WGSL pads (a vec3 takes 16 bytes; a struct's size is a multiple of its largest member's alignment), so add padding fields to that Rust type until both sizes agree."),
            ],
        ));
    }
    if let Some(line) = p.line("do not contain required usage flags") {
        let kind = if line.contains("TextureUsages") {
            "Texture"
        } else {
            "Buffer"
        };
        let has = between(line, "Usages(", ")").unwrap_or("");
        let needs = line
            .rsplit("Usages(")
            .next()
            .unwrap_or("")
            .trim_end_matches(')');
        let flags = |s: &str| -> String {
            s.split(" | ")
                .filter(|f| !f.is_empty())
                .map(|f| format!("wgpu::{kind}Usages::{f}"))
                .collect::<Vec<_>>()
                .join(" | ")
        };
        let combined = [has, needs]
            .iter()
            .filter(|s| !s.is_empty())
            .copied()
            .collect::<Vec<_>>()
            .join(" | ");
        let add_flag = format!(
            "Add the flag where it is created: `usage: {}`.",
            flags(&combined)
        );
        // A uniform buffer bound where the shader declares var<storage> (or the reverse) with
        // the pipeline's layout taken from the shader (`layout: None`): the buffer's usage
        // says what it was made for, so the shader's declaration is the likelier slip, and
        // its fix comes first (exercise 5's time step, declared var<storage>, was told to
        // make the buffer a storage buffer).
        let declared = |flag: &str| has.split(" | ").any(|f| f == flag);
        let shader_side = match needs {
            "STORAGE" if declared("UNIFORM") && !declared("STORAGE") => Some(
                "The buffer is made for a uniform: if the shader declares this binding \
                 `var<storage>`, declare it `var<uniform>` instead.",
            ),
            "UNIFORM" if declared("STORAGE") && !declared("UNIFORM") => Some(
                "The buffer is made for storage: if the shader declares this binding \
                 `var<uniform>`, declare it `var<storage, read>` (or `read_write`) instead.",
            ),
            _ => None,
        };
        let hints = match shader_side.filter(|_| kind == "Buffer") {
            Some(shader) => vec![
                shader.to_string(),
                format!(
                    "Or, if it is meant to be bound that way, add the flag where it is created: \
                     `usage: {}`.",
                    flags(&combined)
                ),
            ],
            None => vec![add_flag],
        };
        return Some((
            if kind == "Buffer" {
                Diagnosis::BufferUsageMissing
            } else {
                Diagnosis::TextureUsageMissing
            },
            format!(
                "{} was created without {}, which {} needs",
                capitalise(&object_label(line, kind)),
                flags(needs),
                p.call
            ),
            hints,
        ));
    }
    if let Some(line) = p.line("requires vertex buffer") {
        let slot = number_after(line, "vertex buffer").unwrap_or(0);
        return Some((
            Diagnosis::VertexBufferNotSet,
            format!("The pipeline reads vertex buffer slot {slot}, but no buffer was set there before the draw"),
            vec![format!("Call pass.set_vertex_buffer({slot}, self.vertex_buffer.slice(..)) after set_pipeline and before draw.")],
        ));
    }
    // wgpu says "Index N extends beyond limit M" for draw_indexed, with M = 0 when no index
    // buffer is bound, and "Vertex N extends beyond limit M" for draw: two mistakes, two texts.
    // The hints name no exercise's code (an exercise's vertex array may be called anything).
    if let Some(line) = p
        .line("extends beyond limit")
        .filter(|l| l.trim_start().starts_with("Index "))
    {
        let index = number_after(line, "Index").unwrap_or(0);
        let limit = number_after(line, "limit").unwrap_or(0);
        let message = if limit == 0 {
            format!("draw_indexed reads {index} indices, but no index buffer is bound")
        } else {
            format!(
                "draw_indexed reads {index} indices, but the index buffer bound holds only {limit}"
            )
        };
        return Some((
            Diagnosis::DrawBeyondIndexBuffer,
            message,
            vec![
                "Bind the indices before the draw: pass.set_index_buffer(buffer.slice(..), wgpu::IndexFormat::Uint16) (Uint32 for u32 indices), and draw_indexed(0..n, 0, 0..1) with n the number of indices written into it.".into(),
            ],
        ));
    }
    if let Some(line) = p.line("extends beyond limit") {
        let vertex = number_after(line, "Vertex").unwrap_or(0);
        let limit = number_after(line, "limit").unwrap_or(0);
        return Some(draw_beyond_vertex_buffer(vertex, limit, facts));
    }
    if p.mentions("COPY_BYTES_PER_ROW_ALIGNMENT") {
        return Some((
            Diagnosis::BytesPerRowAlignment,
            format!(
                "bytes_per_row in {} is not a multiple of 256, which copies between a texture and a buffer need",
                p.call
            ),
            vec![
                "Round each row up: let padded = (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT; size the buffer padded * height and drop the padding when reading rows back.".into(),
            ],
        ));
    }
    if p.mentions("Number of bytes per row is less than the number of bytes in a complete row") {
        return Some((
            Diagnosis::BytesPerRowTooSmall,
            format!(
                "bytes_per_row in {} is smaller than one row of the texture",
                p.call
            ),
            vec![
                "A row of an RGBA8 texture is 4 bytes per pixel: bytes_per_row: Some(4 * width)."
                    .into(),
            ],
        ));
    }
    // `queue.write_texture` with fewer bytes than the copy needs: "Copy of 0..262144 would end
    // up overrunning the bounds of the Source buffer of size 196608".
    if let Some(line) = p.line("would end up overrunning the bounds of the Source buffer") {
        let needed = between(line, "..", " would").and_then(|n| n.trim().parse::<u64>().ok());
        let given = number_after(line, "buffer of size");
        let mut message = format!(
            "{} copies more bytes than the data you gave it holds",
            p.call
        );
        let mut hints = Vec::new();
        if let (Some(needed), Some(given)) = (needed, given) {
            message = format!("{} needs {needed} bytes but the data holds {given}", p.call);
            // The course's textures are RGBA8: 4 bytes a pixel. Data of 3 bytes a pixel is the
            // classic missing alpha byte.
            if needed % 4 == 0 && given * 4 == needed * 3 {
                message.push_str(
                    ": 3 bytes per pixel, where an Rgba8 texture needs 4 (red, green, blue and alpha)",
                );
                hints.push(
                    "Push an alpha byte (255) after red, green and blue for every pixel of the texture's data.".into(),
                );
            } else if needed > 0 && given > 0 {
                hints.push(format!(
                    "The copy covers bytes_per_row x rows_per_image; the data must hold that many bytes ({needed}), {:.2} times what it holds.",
                    needed as f64 / given as f64
                ));
            }
        }
        hints.push("An Rgba8 texture of W x H pixels needs 4 * W * H bytes, with bytes_per_row: Some(4 * W).".into());
        return Some((Diagnosis::CopyOverrun, message, hints));
    }
    if p.mentions("Non-filterable float textures can't be sampled with a filtering sampler") {
        return Some((
            Diagnosis::TextureNotFilterable,
            "The texture's layout entry says it cannot be filtered (filterable: false), but the shader samples it with a Filtering sampler".into(),
            vec!["In the texture's BindGroupLayoutEntry write `sample_type: wgpu::TextureSampleType::Float { filterable: true }` (or make the sampler's entry NonFiltering and both of its filters Nearest).".into()],
        ));
    }
    None
}

/// "Vertex N extends beyond limit M": either the draw asks for more vertices than were written,
/// or the stride is larger than one vertex, so that the bytes written hold fewer of them
/// (a 24-byte stride over six 20-byte vertices reads five). wgpu's words cannot tell the two
/// apart; the Rust's layout can: a `size_of::<T>()` stride is one whole vertex, so the draw
/// count is the slip; a literal stride is the likelier one, and certain when it differs from
/// the struct's size. Knowing nothing, both are said and neither is asserted.
fn draw_beyond_vertex_buffer(vertex: u64, limit: u64, facts: &VertexFacts) -> Explained {
    let asks =
        format!("The draw asks for {vertex} vertices, but the vertex buffer holds only {limit}");
    let how = "pass.draw(0..n, 0..1) with n the length of the vertex array written into the buffer; with an index buffer, draw_indexed(0..number_of_indices, 0, 0..1).";
    let draw = format!("Draw as many vertices as the vertex buffer holds: {how}");
    let code = Diagnosis::DrawBeyondVertexBuffer;
    if facts.stride_is_size_of {
        return (code, asks, vec![draw]);
    }
    let Some((stride, file, line)) = &facts.literal_stride else {
        return (
            code,
            format!("{asks}: the draw count is larger than the vertices written, or the array_stride is larger than one vertex"),
            vec![
                format!("If the draw count is larger than the vertices written: {how}"),
                "If the draw count is the vertex array's length, the array_stride is too large: it must be the size of one vertex, std::mem::size_of::<Vertex>() as u64.".into(),
            ],
        );
    };
    let fix = |name: &str| {
        format!("write array_stride: std::mem::size_of::<{name}>() as u64 at {file}:{line}")
    };
    match &facts.vertex {
        Some((name, size)) if size == stride => (
            code,
            format!("{asks} (the array_stride of {stride} is one `{name}`, as it should be)"),
            vec![draw],
        ),
        Some((name, size)) => {
            // `vertex` vertices of `size` bytes read with `stride` make this many: when it is
            // wgpu's limit, the draw count is the vertex array's length and the stride is all.
            let read = vertex * size / stride.max(&1);
            let arithmetic = if read == limit {
                format!(" ({vertex} vertices of {size} bytes read {stride} bytes at a time are {read}: what wgpu found)")
            } else {
                String::new()
            };
            (
                code,
                format!("{asks}: array_stride is {stride}, but a `{name}` is {size} bytes{arithmetic}"),
                vec![
                    format!("The stride is the size of one vertex: {}.", fix(name)),
                    format!("Then, if the draw still asks for too many: {how}"),
                ],
            )
        }
        None => (
            code,
            format!("{asks}: the array_stride is written as {stride} ({file}:{line}); if a vertex is smaller, the buffer holds fewer vertices than were written"),
            vec![
                format!("Check the stride first: {}.", fix("Vertex")),
                format!("If the stride is one vertex, the draw asks for too many: {how}"),
            ],
        ),
    }
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

/// naga's address space as WGSL spells it: `Uniform` is `var<uniform>`.
fn wgsl_space(naga: &str) -> String {
    if naga.starts_with("Uniform") {
        "`var<uniform>`".into()
    } else if naga.contains("STORE") {
        "`var<storage, read_write>`".into()
    } else if naga.starts_with("Storage") {
        "`var<storage, read>`".into()
    } else {
        format!("`{naga}`")
    }
}

/// The layout entry's buffer type in wgpu's spelling.
fn layout_space(naga: &str) -> String {
    if naga.starts_with("Uniform") {
        "BufferBindingType::Uniform".into()
    } else if naga.contains("STORE") {
        "BufferBindingType::Storage { read_only: false }".into()
    } else if naga.starts_with("Storage") {
        "BufferBindingType::Storage { read_only: true }".into()
    } else {
        naga.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_come_out_of_wgpu_lines() {
        assert_eq!(
            number_after("Vertex 6 extends beyond limit 3", "limit"),
            Some(3)
        );
        assert_eq!(
            between("Usages(UNIFORM) of", "Usages(", ")"),
            Some("UNIFORM")
        );
        assert_eq!(
            object_label("of Buffer with 'Uniform Buffer' label do", "Buffer"),
            "the buffer 'Uniform Buffer'"
        );
        assert_eq!(
            object_label("of Buffer with '' label do", "Buffer"),
            "a buffer without a label"
        );
    }

    /// The same wgpu text, blamed on the stride or the draw by what the Rust's layout says.
    #[test]
    fn a_draw_beyond_the_buffer_leads_with_the_stride_when_the_rust_s_stride_is_the_slip() {
        let p = Parsed::new("Validation Error\n\nCaused by:\n  In RenderPass::end\n    In a draw command, kind: Draw\n    Vertex 6 extends beyond limit 5 imposed by the buffer in slot 0.\n");
        let literal = |vertex| VertexFacts {
            literal_stride: Some((24, "src/main.rs".into(), 24)),
            vertex,
            ..Default::default()
        };
        let (_, message, hints) = explain(&p, &literal(Some(("Vertex".into(), 20)))).unwrap();
        assert!(
            message.contains("array_stride is 24, but a `Vertex` is 20 bytes"),
            "{message}"
        );
        assert!(hints[0].starts_with("The stride is the size of one vertex: write array_stride: std::mem::size_of::<Vertex>() as u64 at src/main.rs:24"), "{hints:?}");
        // A literal stride of a size not known: still the stride first.
        let (_, _, hints) = explain(&p, &literal(None)).unwrap();
        assert!(hints[0].starts_with("Check the stride first"), "{hints:?}");
        // The stride is one whole vertex: the draw count is the slip.
        let (_, _, hints) = explain(&p, &literal(Some(("Vertex".into(), 24)))).unwrap();
        assert!(hints[0].starts_with("Draw as many vertices"), "{hints:?}");
        let size_of = VertexFacts {
            stride_is_size_of: true,
            ..Default::default()
        };
        let (_, _, hints) = explain(&p, &size_of).unwrap();
        assert_eq!(hints.len(), 1);
        // Knowing nothing: both, neither asserted.
        let (_, message, hints) = explain(&p, &VertexFacts::default()).unwrap();
        assert!(message.contains("or the array_stride is larger than one vertex"));
        assert!(
            hints[0].starts_with("If the draw count is larger"),
            "{hints:?}"
        );
    }
}
