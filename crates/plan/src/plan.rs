//! An exercise's plan: every check it is graded on, with its title, points and visibility,
//! decided from the course data alone before anything runs.
//!
//! The stages of a check (files, shaders, build, run and scenes) fill planned checks in; a
//! check that no stage filled is reported as not run, with the reason of the stage that stopped
//! it. So the list of checks and `max_score` are the same for a stub, a solution and every way
//! of failing, which is what a class summary, Gradescope's statistics and a CSV need.
//!
//! The check constructors below are the only place a check's title and points are decided:
//! the graders start from them ([`Plan::blank`] or the functions themselves).

use crate::check_id::CheckId;
use crate::course::{ExerciseSpec, SceneSpec, SimulationSpec};
use crate::report::CheckResult;

/// The stage that fills a check in, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// The exercise's files are read.
    Files,
    /// Each WGSL file is validated, then its entry points, interface and bounds are checked.
    Shaders,
    /// cargo builds the Rust.
    Build,
    /// The program renders the scenes, and each scene's outputs are graded.
    Scenes,
}

/// One planned check: the stage that fills it and the check as it stands before it runs.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The stage that fills it in.
    pub stage: Stage,
    /// Title, points and visibility; verdict and message are the stage's.
    pub check: CheckResult,
}

/// Every check of one grading of an exercise, in report order.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The checks, in the order the report lists them.
    pub checks: Vec<Planned>,
}

impl Plan {
    /// The plan for `exercise` graded on `scenes` (its public scenes, and any hidden ones).
    pub fn new(exercise: &ExerciseSpec, scenes: &[SceneSpec]) -> Plan {
        let mut checks = vec![Planned {
            stage: Stage::Files,
            check: files(),
        }];
        for shader in &exercise.shaders {
            let file = &shader.file;
            let mut add = |check| {
                checks.push(Planned {
                    stage: Stage::Shaders,
                    check,
                })
            };
            add(wgsl(file));
            add(entry_points(file));
            if exercise.interface_checked() {
                add(interface(file));
            }
            if shader.length_guard.is_some() {
                add(bounds(file));
            }
        }
        checks.push(Planned {
            stage: Stage::Build,
            check: build(),
        });
        for scene in scenes {
            for check in scene_checks(scene) {
                checks.push(Planned {
                    stage: Stage::Scenes,
                    check,
                });
            }
        }
        Plan { checks }
    }

    /// The planned check with this id, as it stands before it runs.
    ///
    /// # Panics
    /// When the id is not planned: a grader filling in a check the plan does not have is a bug
    /// in the grader (the course test grades every exercise through [`Plan::assemble`], which
    /// catches it).
    pub fn blank(&self, id: &CheckId) -> CheckResult {
        self.checks
            .iter()
            .find(|p| &p.check.name == id)
            .map(|p| p.check.clone())
            .unwrap_or_else(|| panic!("check {id} is not in the plan"))
    }

    /// The ids, in report order.
    pub fn ids(&self) -> impl Iterator<Item = &CheckId> {
        self.checks.iter().map(|p| &p.check.name)
    }

    /// The report's checks: each planned check as its stage filled it, or, when no stage did,
    /// not run with `not_run(stage)` as the reason. Title, points and visibility always come
    /// from the plan. A filled check the plan does not have is an error (a grader bug).
    pub fn assemble(
        &self,
        filled: Vec<CheckResult>,
        not_run: impl Fn(Stage) -> String,
    ) -> Result<Vec<CheckResult>, UnplannedCheck> {
        let mut filled: Vec<Option<CheckResult>> = filled.into_iter().map(Some).collect();
        let mut out = Vec::with_capacity(self.checks.len());
        for planned in &self.checks {
            let found = filled
                .iter_mut()
                .find(|c| c.as_ref().is_some_and(|c| c.name == planned.check.name))
                .and_then(Option::take);
            let check = match found {
                Some(mut check) => {
                    let plan = &planned.check;
                    check.title.clone_from(&plan.title);
                    check.max_score = plan.max_score;
                    check.score = check.score.clamp(0.0, plan.max_score);
                    check.hidden = plan.hidden;
                    check.bonus = plan.bonus;
                    check
                }
                None => planned.check.clone().skip(not_run(planned.stage)),
            };
            out.push(check);
        }
        if let Some(extra) = filled.into_iter().flatten().next() {
            return Err(UnplannedCheck(extra.name));
        }
        Ok(out)
    }
}

/// A grader filled in a check the plan does not have.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnplannedCheck(pub CheckId);

impl std::fmt::Display for UnplannedCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the grader produced check {}, which the exercise's plan does not have (a bug in the \
             grader: please report it)",
            self.0
        )
    }
}

impl std::error::Error for UnplannedCheck {}

/// The checks of one scene, in report order: its image, each pass of its chain graded on its
/// own, its particle buffer, its named outputs.
pub fn scene_checks(scene: &SceneSpec) -> Vec<CheckResult> {
    let mut checks = vec![scene_image(scene)];
    if scene.grades_stages() {
        checks.extend(scene.chain.iter().map(|pass| stage(scene, pass)));
    }
    if let Some(sim) = &scene.simulation {
        checks.push(particles(scene, sim));
    }
    checks.extend(scene.outputs.iter().map(|name| output(scene, name)));
    checks
}

/// `files`.
pub fn files() -> CheckResult {
    CheckResult::new(CheckId::Files, "The exercise's files are there", 0.0)
}

/// `wgsl:FILE`.
pub fn wgsl(file: &str) -> CheckResult {
    CheckResult::new(
        CheckId::Wgsl(file.into()),
        format!("{file} is valid WGSL"),
        0.0,
    )
}

/// `entry-points:FILE`.
pub fn entry_points(file: &str) -> CheckResult {
    CheckResult::new(
        CheckId::EntryPoints(file.into()),
        format!("{file} has the course's entry points"),
        0.0,
    )
}

/// `interface:FILE`.
pub fn interface(file: &str) -> CheckResult {
    CheckResult::new(
        CheckId::Interface(file.into()),
        format!("{file} matches what the Rust binds"),
        0.0,
    )
}

/// `bounds:FILE`.
pub fn bounds(file: &str) -> CheckResult {
    CheckResult::new(
        CheckId::Bounds(file.into()),
        format!("{file} guards its index with arrayLength"),
        0.0,
    )
}

/// `build`.
pub fn build() -> CheckResult {
    CheckResult::new(CheckId::Build, "Rust builds", 0.0)
}

/// `scene:NAME`: the scene's image.
pub fn scene_image(scene: &SceneSpec) -> CheckResult {
    let kind = if scene.hidden {
        "hidden scene"
    } else {
        "scene"
    };
    let title = if scene.time != 0.0 {
        format!(
            "{kind} {} ({}x{}, t = {} s)",
            scene.name, scene.width, scene.height, scene.time
        )
    } else {
        format!("{kind} {} ({}x{})", scene.name, scene.width, scene.height)
    };
    let title = if scene.bonus {
        format!("bonus {title}")
    } else {
        title
    };
    of_scene(
        CheckResult::new(CheckId::Scene(scene.name.clone()), title, scene.points),
        scene,
    )
}

/// `stage:SCENE:PASS`: a pass of a post-processing chain, graded on its own.
pub fn stage(scene: &SceneSpec, pass: &str) -> CheckResult {
    let bonus = if scene.bonus { "bonus " } else { "" };
    of_scene(
        CheckResult::new(
            CheckId::Stage {
                scene: scene.name.clone(),
                pass: pass.to_string(),
            },
            format!("{bonus}pass {pass} of scene {}", scene.name),
            scene.stage_points,
        ),
        scene,
    )
}

/// `particles:SCENE`: the particle buffer against the CPU reference.
pub fn particles(scene: &SceneSpec, sim: &SimulationSpec) -> CheckResult {
    let effects: Vec<String> = sim.effects.iter().map(ToString::to_string).collect();
    of_scene(
        CheckResult::new(
            CheckId::Particles(scene.name.clone()),
            format!(
                "{}particles of scene {} ({} particles, {} steps, {})",
                if scene.bonus { "bonus: " } else { "" },
                scene.name,
                sim.particles,
                sim.steps,
                effects.join("+")
            ),
            sim.points,
        ),
        scene,
    )
}

/// `output:SCENE:NAME`: a named output graded as a fact, worth the scene's `output_points`.
pub fn output(scene: &SceneSpec, name: &str) -> CheckResult {
    let title = kata_course::vocabulary::fact_title(name, &scene.name, scene.hidden);
    of_scene(
        CheckResult::new(
            CheckId::Output {
                scene: scene.name.clone(),
                name: name.to_string(),
            },
            title,
            scene.output_points,
        ),
        scene,
    )
}

fn of_scene(mut check: CheckResult, scene: &SceneSpec) -> CheckResult {
    check.hidden = scene.hidden;
    check.bonus = scene.bonus;
    check
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::course::Course;

    #[test]
    fn every_exercise_plans_each_check_once_with_the_course_points() {
        let course = Course::load().unwrap();
        for exercise in &course.exercises {
            let plan = Plan::new(exercise, &exercise.scenes);
            let ids: Vec<String> = plan.ids().map(ToString::to_string).collect();
            let mut unique = ids.clone();
            unique.sort();
            unique.dedup();
            assert_eq!(unique.len(), ids.len(), "{}: {ids:?}", exercise.id);
            // The points of the plan are the course's: scenes, passes, particles and outputs.
            let planned: f64 = plan
                .checks
                .iter()
                .filter(|p| !p.check.bonus)
                .map(|p| p.check.max_score)
                .sum();
            let course_points: f64 = exercise
                .scenes
                .iter()
                .filter(|s| !s.bonus)
                .map(|s| {
                    let passes = if s.grades_stages() { s.chain.len() } else { 0 };
                    s.points
                        + s.stage_points * passes as f64
                        + s.simulation.as_ref().map_or(0.0, |sim| sim.points)
                        + s.output_points * s.outputs.len() as f64
                })
                .sum();
            assert_eq!(planned, course_points, "{}", exercise.id);
            assert!(planned > 0.0, "{}", exercise.id);
        }
    }

    #[test]
    fn assembling_keeps_the_plan_and_names_why_a_check_did_not_run() {
        let course = Course::load().unwrap();
        let ex4 = course.exercise("ex4").unwrap();
        let plan = Plan::new(ex4, &ex4.scenes);
        let built = plan.blank(&CheckId::Build).pass("built");
        let checks = plan
            .assemble(vec![built], |stage| format!("Not run: {stage:?}"))
            .unwrap();
        assert_eq!(checks.len(), plan.checks.len());
        let quad = checks.iter().find(|c| c.name == "scene:quad").unwrap();
        assert_eq!(quad.message, "Not run: Scenes");
        assert_eq!(quad.max_score, 7.0);
        let fact = checks
            .iter()
            .find(|c| c.name == "output:quad:checkerboard")
            .unwrap();
        assert_eq!(fact.max_score, 3.0);
        assert!(checks.iter().find(|c| c.name == "build").unwrap().passed);

        let stray = CheckResult::new(CheckId::Scene("nowhere".into()), "x", 1.0).pass("x");
        let e = plan.assemble(vec![stray], |_| String::new()).unwrap_err();
        assert_eq!(e.0, CheckId::Scene("nowhere".into()));
    }
}
