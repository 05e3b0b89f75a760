//! The course as shipped: every solution scores full marks, every stub fails and says what is
//! missing.

use crate::support::{check, harness, harness_with_env};

/// The course's exercise ids, in course order, from the course itself: a new exercise is
/// covered by its course file alone.
fn exercises() -> Vec<String> {
    harness::course::Course::load()
        .unwrap()
        .exercises
        .into_iter()
        .map(|e| e.id)
        .collect()
}

#[test]
fn every_solution_scores_full_marks() {
    for ex in exercises() {
        let ex = ex.as_str();
        let mut args = vec!["check", ex, "--solution", "--format", "json", "-q"];
        // ex5's grading also writes its page: page.rs checks it from this same run.
        if ex == "ex5" {
            args.push("--page");
        }
        let run = harness(&args);
        assert_eq!(run.code(), 0, "{}", run.explain());
        if ex == "ex5" {
            crate::page::assert_passed_ex5_page(&run);
        }
        let report = run.json();
        assert_eq!(report["passed"], true, "{}", run.explain());
        assert!(report["max_score"].as_f64().unwrap() > 0.0);
        // Bonus scenes add to the score beyond max_score: every check must pass.
        for check in report["checks"].as_array().unwrap() {
            assert_eq!(check["verdict"], "pass", "{ex}: {check:#}");
        }
        assert!(
            report["score"].as_f64() >= report["max_score"].as_f64(),
            "{}",
            run.explain()
        );
        assert_eq!(report["exercise"], ex);
        assert!(
            report["adapter"]["name"]
                .as_str()
                .unwrap()
                .contains("llvmpipe"),
            "graded on lavapipe by default: {}",
            run.explain()
        );
    }
}

#[test]
fn every_stub_fails_and_names_what_is_missing() {
    // (exercise, the check that fails first with points, the diagnosis, a word the message has)
    let expected = [
        ("ex1", "scene:clear", "todo", "clear the target"),
        (
            "ex2",
            "scene:triangle",
            "todo",
            "create the render pipeline",
        ),
        ("ex3", "scene:t1", "ignores_time", "does not move with time"),
        ("ex4", "scene:quad", "todo", "make_checkerboard"),
        (
            "ex5",
            "bounds:compute.wgsl",
            "missing_length_guard",
            "arrayLength",
        ),
        (
            "ex6",
            "stage:bloom:threshold",
            "threshold_keeps_dark",
            "keeps the dark pixels",
        ),
        (
            "ex7",
            "scene:small",
            "nothing_drawn",
            "fs_fill returns alpha 0",
        ),
    ];
    for (ex, name, diagnosis, words) in expected {
        let run = harness(&["check", ex, "--format", "json", "-q"]);
        assert_eq!(run.code(), 1, "{}", run.explain());
        let report = run.json();
        assert_eq!(report["passed"], false);
        let failed = check(&report, name);
        assert_eq!(failed["passed"], false, "{}", run.explain());
        assert_eq!(failed["diagnosis"], diagnosis, "{}", run.explain());
        let message = failed["message"].as_str().unwrap();
        assert!(message.contains(words), "{ex}: {message}");
    }
}

#[test]
fn stubs_have_todo_markers_and_the_course_has_hints() {
    let root = crate::support::root();
    for ex in exercises() {
        let ex = ex.as_str();
        // The marker is in src/main.rs, or in the shaders where the Rust is the framework's
        // (ex7: headless::sdf).
        let folder = root.join("exercises").join(ex);
        let marked = std::fs::read_dir(&folder)
            .unwrap()
            .map(|entry| entry.unwrap().path())
            .filter(|path| path.extension().is_some_and(|e| e == "wgsl"))
            .chain([folder.join("src/main.rs")])
            .any(|path| {
                std::fs::read_to_string(path)
                    .unwrap()
                    .contains(&format!("TODO({ex})"))
            });
        assert!(marked, "{ex} stub has no TODO({ex}) marker");
    }
    let run = harness(&["list"]);
    assert_eq!(run.code(), 0, "{}", run.explain());
    for ex in exercises() {
        let ex = ex.as_str();
        assert!(run.stdout().contains(ex), "{}", run.explain());
    }
    // The columns line up whatever the course's titles and sections are (ex6's and ex7's
    // sections are longer than a fixed width once was): each section starts where the others do.
    let course = harness::course::Course::load().unwrap();
    let out = run.stdout();
    let starts: Vec<usize> = course
        .exercises
        .iter()
        .map(|ex| {
            let line = out
                .lines()
                .find(|l| l.starts_with(&format!("{} ", ex.id)))
                .unwrap_or_else(|| panic!("no line for {}:\n{out}", ex.id));
            let byte = line.find(&ex.section).expect("the section is shown");
            line[..byte].chars().count()
        })
        .collect();
    assert!(starts.windows(2).all(|w| w[0] == w[1]), "{starts:?}\n{out}");
}

#[test]
fn an_unknown_exercise_is_a_harness_error_with_the_list() {
    let run = harness(&["check", "ex99", "--format", "json", "-q"]);
    assert_eq!(run.code(), 2, "{}", run.explain());
    let error = run.json()["error"].as_str().unwrap().to_string();
    assert!(error.contains("ex1, ex2, ex3"), "{error}");
}

#[test]
fn a_missing_submission_folder_is_reported_not_crashed() {
    let run = harness(&[
        "check",
        "ex2",
        "--submission",
        "/nonexistent/kata",
        "--format",
        "json",
        "-q",
    ]);
    assert_eq!(run.code(), 1, "{}", run.explain());
    let report = run.json();
    assert_eq!(check(&report, "files")["passed"], false);
    assert_eq!(check(&report, "scene:triangle")["verdict"], "skipped");
}

#[test]
fn compare_prints_canonical_ssim() {
    let reference = crate::support::root().join("reference/ex2/triangle.png");
    let path = reference.to_str().unwrap();
    let run = harness(&["compare", path, path, "--format", "json"]);
    assert_eq!(run.code(), 0, "{}", run.explain());
    assert_eq!(run.json()["ssim"], 1.0);
}

#[test]
fn check_all_grades_every_solution_in_course_order() {
    let run = harness(&["check", "--all", "--solution", "--format", "json", "-q"]);
    assert_eq!(run.code(), 0, "{}", run.explain());
    let ids: Vec<String> = run
        .json()
        .as_array()
        .expect("an array of reports")
        .iter()
        .map(|r| r["exercise"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(ids, exercises());
}

#[test]
fn no_vulkan_adapter_names_the_package_to_install() {
    // An ICD list naming no driver: the Vulkan loader then finds no adapter at all.
    let env = [
        ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
        ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
    ];
    for format in ["text", "json"] {
        let run = harness_with_env(
            &["check", "ex1", "--solution", "--format", format, "-q"],
            &env,
        );
        assert_eq!(run.code(), 2, "{}", run.explain());
        let stderr = String::from_utf8_lossy(&run.output.stderr).into_owned();
        assert!(stderr.contains("mesa-vulkan-drivers"), "{}", run.explain());
        if format == "json" {
            assert!(run.json()["error"]
                .as_str()
                .unwrap()
                .contains("mesa-vulkan-drivers"));
        }
    }
}

#[test]
fn the_course_file_guide_lists_the_hintable_codes_and_every_field() {
    // docs/course-file.md is what an instructor writes a course file from: its list of the
    // codes `diagnosis_hints` accepts is the grader's own, and every field it names is one the
    // course files may hold (a misspelt field is refused at load, so a wrong guide would
    // send an instructor into that error).
    let guide =
        std::fs::read_to_string(crate::support::root().join("docs/course-file.md")).unwrap();
    let section = guide
        .split("## Diagnosis codes a `diagnosis_hints` entry may name")
        .nth(1)
        .expect("the guide's section on diagnosis codes")
        .split("What each means")
        .next()
        .unwrap();
    let listed: Vec<&str> = section.split('`').skip(1).step_by(2).collect();
    assert_eq!(
        listed,
        harness::compare::hints::HINTABLE.to_vec(),
        "docs/course-file.md lists other codes than compare/hints.rs's HINTABLE"
    );
    // Every field the guide's tables name appears in some course file or in the course model.
    let model = ["crates/course/src/course.rs"]
        .map(|p| std::fs::read_to_string(crate::support::root().join(p)).unwrap())
        .join("\n");
    for row in guide.lines().filter(|l| l.starts_with("| `")) {
        for field in row.split('|').nth(1).unwrap().split('`').skip(1).step_by(2) {
            assert!(
                model.contains(&format!("pub {field}:"))
                    || model.contains(&format!("rename = \"{field}\"")),
                "docs/course-file.md names a field `{field}` that the course model does not have"
            );
        }
    }
}
