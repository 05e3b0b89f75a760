//! Exercise 6 (course section 16): bloom. The framework owns the render-to-texture plumbing
//! (`headless::post`): it draws a scene into a texture and runs your fragment shaders in
//! `bloom.wgsl` as full-screen passes, in the order each scene declares. There is no Rust to
//! write; grade your shaders with `cargo run -p harness -- check ex6`.

fn main() -> std::process::ExitCode {
    headless::post::run()
}
