//! shader-kata's course model, a crate of its own (the harness re-exports its modules as
//! `harness::course`, `harness::workspace` and `harness::submission`): the course files of
//! `harness/course/` read and checked ([`course`]), the names a course file may use that the
//! comparators give meaning to ([`vocabulary`]), the workspace being graded ([`workspace`]) and
//! a submission's files ([`submission`]).

pub mod course;
pub mod submission;
pub mod vocabulary;
pub mod workspace;

// The other crates under their module names, so that `crate::report::...` paths read as they
// do in the harness.
use kata_diagnostic as diagnostic;
use kata_particles as particles;
use kata_report::report;
