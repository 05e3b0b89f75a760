//! The grade report and its formats: one [`report::GradeReport`] per exercise graded, its checks
//! named by [`check_id::CheckId`], rendered by [`render`] as text, JSON, JUnit, Gradescope or
//! GitHub Classroom, and summed over a batch by [`summary`].
//!
//! Nothing here grades: the harness fills reports in, and everything here only reads them.

pub mod check_id;
pub mod render;
pub mod report;
pub mod summary;
