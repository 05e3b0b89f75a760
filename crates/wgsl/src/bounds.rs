//! Does a compute entry point guard its index against `arrayLength`?
//!
//! Exercise 5 dispatches whole workgroups of 64: 10,000 particles run 157 groups, 10,048
//! invocations, and the last 48 have no particle. Without `if i >= arrayLength(&particles)
//! { return; }` they index past the end. wgpu's bounds-check policy then hides the mistake on
//! many devices (lavapipe discards the writes: measured, the buffer comes back identical), so
//! the grader cannot rely on seeing it in the output and checks the shader itself: the entry
//! point must compare something with an `arrayLength(...)` of the storage array it writes.

use naga::{BinaryOperator, Expression, Module, ShaderStage};

use super::source::line_col;
use kata_diagnostic::Diagnostic;

/// A diagnostic when the compute entry point `entry` never compares anything with an
/// `arrayLength(...)`; `None` when it does (or when there is no such entry point: the
/// entry-point check reports that).
pub fn missing_length_guard(
    display_path: &str,
    source: &str,
    module: &Module,
    entry: &str,
) -> Option<Diagnostic> {
    let ep = module
        .entry_points
        .iter()
        .find(|e| e.name == entry && e.stage == ShaderStage::Compute)?;
    let fun = &ep.function;
    let is_length =
        |h: naga::Handle<Expression>| matches!(fun.expressions[h], Expression::ArrayLength(_));
    let guarded = fun.expressions.iter().any(|(_, e)| match *e {
        Expression::Binary { op, left, right } => {
            matches!(
                op,
                BinaryOperator::Less
                    | BinaryOperator::LessEqual
                    | BinaryOperator::Greater
                    | BinaryOperator::GreaterEqual
                    | BinaryOperator::Equal
                    | BinaryOperator::NotEqual
            ) && (is_length(left) || is_length(right))
        }
        _ => false,
    });
    if guarded {
        return None;
    }
    // Point at the entry point's `fn` line.
    let at = source
        .find(&format!("fn {entry}"))
        .map(|offset| line_col(source, offset));
    let mut d = Diagnostic::error(format!(
        "`{entry}` never compares its index with `arrayLength(...)`: the last workgroup runs \
         invocations past the end of the array (10,000 particles in groups of 64 run 10,048), \
         and they must do nothing"
    ))
    .with_hint(format!(
        "begin {entry} with `let i = id.x; if i >= arrayLength(&particles) {{ return; }}`, as \
         the course does"
    ));
    d.location = Some(kata_diagnostic::Location {
        file: display_path.to_string(),
        line: at.map(|(l, _)| l),
        column: at.map(|(_, c)| c),
    });
    Some(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GUARDED: &str = "
struct Particle { position: vec2<f32>, velocity: vec2<f32> }
@group(0) @binding(0) var<storage, read_write> particles: array<Particle>;
@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&particles) { return; }
    particles[i].position = particles[i].position + particles[i].velocity;
}";

    fn check(src: &str) -> Option<Diagnostic> {
        let module = naga::front::wgsl::parse_str(src).unwrap();
        missing_length_guard("compute.wgsl", src, &module, "cs_main")
    }

    #[test]
    fn the_course_guard_passes_and_its_absence_is_found_at_the_fn_line() {
        assert!(check(GUARDED).is_none());
        assert!(check(&GUARDED.replace(
            "if i >= arrayLength(&particles) { return; }",
            "if i < arrayLength(&particles) {}"
        ))
        .is_none());
        let missing =
            check(&GUARDED.replace("if i >= arrayLength(&particles) { return; }", "")).unwrap();
        assert!(
            missing.message.contains("arrayLength"),
            "{}",
            missing.message
        );
        let loc = missing.location.unwrap();
        assert_eq!((loc.file.as_str(), loc.line), ("compute.wgsl", Some(5)));
    }
}
