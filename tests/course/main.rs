//! Integration tests over the whole course: the real harness binary, real cargo builds, real
//! lavapipe renders. One test binary (ripgrep style); fixtures are described in `support.rs`.

mod batch;
mod bless;
mod browser;
mod classroom;
mod course;
mod dev;
mod diff;
mod fixtures;
mod hostile;
mod module_cycles;
mod new_exercise;
mod page;
mod plan;
mod publish;
mod sandbox;
mod snapshots;
mod support;
mod watch;
