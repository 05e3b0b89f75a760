//! Exercise 7 (course section 17): signed distance fields. The framework makes the glyph's SDF
//! texture and draws the quad; you write the fragment shaders in `sdf.wgsl`. Grade your work
//! with `cargo run -p harness -- check ex7`.

fn main() -> std::process::ExitCode {
    headless::sdf::run()
}
