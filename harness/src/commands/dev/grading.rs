//! The course graded by its own grader: every stub must fail as shipped (a stub that passes
//! teaches nothing), and every solution must pass every check, which also proves that each
//! committed reference re-renders within its scene's threshold.

use super::Finding;
use crate::course::{CompareMode, ExerciseSpec};
use crate::report::{GradeReport, Verdict};

/// A stub's report: it must not pass, and what fails must say something.
pub fn judge_stub(exercise: &ExerciseSpec, report: &GradeReport) -> Vec<Finding> {
    let path = format!("exercises/{}", exercise.id);
    if report.passed {
        return vec![Finding::new(
            "stub-fails",
            path,
            format!(
                "passes as shipped ({} of {} points): replace the solution parts of the stub with \
                 TODOs",
                report.score, report.max_score
            ),
        )];
    }
    let explained = report
        .checks
        .iter()
        .filter(|c| c.verdict == Verdict::Fail)
        .any(|c| !c.message.trim().is_empty());
    if explained {
        Vec::new()
    } else {
        vec![Finding::new(
            "stub-fails",
            path,
            "fails without a message on any failed check: the student would not know why",
        )]
    }
}

/// A solution's report: every check, bonus ones included, must pass.
pub fn judge_solution(exercise: &ExerciseSpec, report: &GradeReport) -> Vec<Finding> {
    report
        .checks
        .iter()
        .filter(|c| c.verdict != Verdict::Pass)
        .map(|c| {
            let reference = match &c.name {
                crate::check_id::CheckId::Scene(scene) => Some(scene),
                _ => None,
            }
            .and_then(|scene| exercise.scenes.iter().find(|s| s.name == *scene))
            .filter(|s| s.compare != CompareMode::Points)
            .map(|s| {
                format!(
                    " (so reference/{}/{}.png does not re-render within its threshold: if the \
                         solution changed on purpose, re-bless with `cargo run -p harness -- \
                         bless {}`)",
                    exercise.id, s.name, exercise.id
                )
            })
            .unwrap_or_default();
            Finding::new(
                "solution-passes",
                format!("solutions/{}", exercise.id),
                format!(
                    "{} is {:?}: {}{reference}",
                    c.name,
                    c.verdict,
                    c.message.lines().next().unwrap_or("")
                ),
            )
        })
        .collect()
}

/// One line per image-graded scene: how the solution's render scores against its reference.
pub fn reference_lines(exercise: &ExerciseSpec, report: &GradeReport) -> Vec<String> {
    exercise
        .scenes
        .iter()
        .filter(|s| s.compare != CompareMode::Points)
        .filter_map(|scene| {
            let check = report
                .checks
                .iter()
                .find(|c| c.name == crate::check_id::CheckId::Scene(scene.name.clone()))?;
            let metric = |name: &str| {
                check
                    .metrics
                    .iter()
                    .find(|m| m.name == name)
                    .map(|m| m.value)
            };
            let measured = match (metric("ssim"), metric("ssim_threshold")) {
                (Some(s), Some(t)) => format!("SSIM {s:.4}, needs {t}"),
                _ => check.message.lines().next().unwrap_or("").to_string(),
            };
            Some(format!(
                "reference/{}/{}.png re-renders: {measured}",
                exercise.id, scene.name
            ))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::course::Course;
    use crate::report::{CheckResult, Timings};

    fn report(checks: Vec<CheckResult>) -> GradeReport {
        GradeReport::new("ex2", "t", "x".into(), None, checks, Timings::default())
    }

    #[test]
    fn a_passing_stub_and_a_failing_solution_are_findings() {
        let course = Course::load().unwrap();
        let ex2 = course.exercise("ex2").unwrap();
        let passing = report(vec![
            CheckResult::new("scene:triangle", "s", 10.0).pass("ok")
        ]);
        assert_eq!(judge_stub(ex2, &passing)[0].check, "stub-fails");
        assert!(judge_solution(ex2, &passing).is_empty());
        let failing = report(vec![
            CheckResult::new("scene:triangle", "s", 10.0).fail("Differs: SSIM 0.4")
        ]);
        assert!(judge_stub(ex2, &failing).is_empty());
        let findings = judge_solution(ex2, &failing);
        assert_eq!(findings.len(), 1);
        assert!(findings[0].message.contains("reference/ex2/triangle.png"));
        let silent = report(vec![CheckResult::new("scene:triangle", "s", 10.0).fail("")]);
        assert_eq!(judge_stub(ex2, &silent).len(), 1);
    }
}
