//! Whole-process figures for `harness bench`: `check ex2` on a copy of the solution after a
//! WGSL-only edit and after a Rust edit, `check ex5 --solution` and `check --all --solution`
//! warm, and batch grading throughput, each timed around the built `harness` binary itself
//! (std::env::current_exe) as a student or CI would run it.

use super::BenchFigure;
use crate::workspace::Workspace;
use anyhow::{bail, Context};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Copies `solutions/EX` (src/ and its shaders) into `dir`, which is emptied first.
fn copy_solution(workspace: &Workspace, exercise: &str, dir: &Path) -> anyhow::Result<()> {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir.join("src"))?;
    let base = workspace.solutions().join(exercise);
    for entry in std::fs::read_dir(base.join("src"))?.flatten() {
        std::fs::copy(entry.path(), dir.join("src").join(entry.file_name()))?;
    }
    for entry in std::fs::read_dir(&base)?.flatten() {
        if entry.path().extension().is_some_and(|e| e == "wgsl") {
            std::fs::copy(entry.path(), dir.join(entry.file_name()))?;
        }
    }
    Ok(())
}

/// Appends a comment to `file`, so its content (and any hash of it) is new.
fn touch_content(file: &Path, tag: &str) -> anyhow::Result<()> {
    let mut text = std::fs::read_to_string(file).with_context(|| file.display().to_string())?;
    text.push_str(&format!("\n// bench edit {tag}\n"));
    std::fs::write(file, text)?;
    Ok(())
}

/// Runs the harness binary with `args`; seconds, and an error unless it exits `expect`.
fn timed(args: &[&str], expect: i32) -> anyhow::Result<f64> {
    let exe = std::env::current_exe().context("locating the harness binary")?;
    let start = Instant::now();
    let out = Command::new(&exe).args(args).output()?;
    let seconds = start.elapsed().as_secs_f64();
    if out.status.code() != Some(expect) {
        bail!(
            "`harness {}` exited {:?}, expected {expect}:\n{}{}",
            args.join(" "),
            out.status.code(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Ok(seconds)
}

fn median_ms(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2] * 1e3
}

/// Scratch folder for the bench's submissions (outside the workspace, like a student's).
fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir()
        .join(format!("shader-kata-bench-{}", std::process::id()))
        .join(name)
}

/// `check/ex2/wgsl-edit` and `check/ex2/rust-edit`: the median of `runs` whole-process checks
/// of a copy of solutions/ex2, each after a fresh edit of shader.wgsl (no rebuild: the binary
/// cache hits) or of src/main.rs (a comment: cargo rebuilds the staged crate).
pub fn check_figures(runs: usize, progress: &dyn Fn(&str)) -> anyhow::Result<Vec<BenchFigure>> {
    let workspace = Workspace::locate();
    let dir = scratch("ex2");
    copy_solution(&workspace, "ex2", &dir)?;
    let d = dir.to_string_lossy().into_owned();
    let args = ["check", "ex2", "--submission", &d, "-q"];
    progress("check ex2: a first run builds the copy");
    timed(&args, 0)?;
    let mut wgsl = Vec::new();
    for i in 0..runs {
        progress(&format!("check ex2 after a WGSL edit ({}/{runs})", i + 1));
        touch_content(&dir.join("shader.wgsl"), &format!("wgsl {i}"))?;
        wgsl.push(timed(&args, 0)?);
    }
    let mut rust = Vec::new();
    for i in 0..runs {
        progress(&format!("check ex2 after a Rust edit ({}/{runs})", i + 1));
        touch_content(
            &dir.join("src/main.rs"),
            &format!("rust {i} {}", std::process::id()),
        )?;
        rust.push(timed(&args, 0)?);
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(vec![
        BenchFigure {
            name: "check/ex2/wgsl-edit".into(),
            value: median_ms(wgsl),
            unit: "ms".into(),
        },
        BenchFigure {
            name: "check/ex2/rust-edit".into(),
            value: median_ms(rust),
            unit: "ms".into(),
        },
    ])
}

/// `check/ex5/solution` and `check/all`: the median of `runs` whole-process warm checks of the
/// solutions (after one run that builds whatever is not built yet), the particle exercise on
/// its own and the whole course.
pub fn course_figures(runs: usize, progress: &dyn Fn(&str)) -> anyhow::Result<Vec<BenchFigure>> {
    let mut out = Vec::new();
    for (name, args) in [
        (
            "check/ex5/solution",
            &["check", "ex5", "--solution", "-q"][..],
        ),
        ("check/all", &["check", "--all", "--solution", "-q"][..]),
    ] {
        progress(&format!("`harness {}`: a first run builds", args.join(" ")));
        timed(args, 0)?;
        let mut times = Vec::new();
        for i in 0..runs {
            progress(&format!(
                "`harness {}` warm ({}/{runs})",
                args.join(" "),
                i + 1
            ));
            times.push(timed(args, 0)?);
        }
        out.push(BenchFigure {
            name: name.into(),
            value: median_ms(times),
            unit: "ms".into(),
        });
    }
    Ok(out)
}

/// `batch/throughput/...`: `harness grade ex2` over `count` copies of the solution, whose
/// shaders all differ; in `same-rust` their Rust is identical (built once), in `distinct-rust`
/// every copy's Rust differs (each is compiled, as a class's submissions are).
pub fn batch_figures(count: usize, progress: &dyn Fn(&str)) -> anyhow::Result<Vec<BenchFigure>> {
    let workspace = Workspace::locate();
    let mut out = Vec::new();
    for distinct in [false, true] {
        let what = if distinct {
            "distinct-rust"
        } else {
            "same-rust"
        };
        let mut dirs = Vec::new();
        for i in 0..count {
            let dir = scratch(&format!("class-{what}/student-{i}"));
            copy_solution(&workspace, "ex2", &dir)?;
            touch_content(&dir.join("shader.wgsl"), &format!("student {i}"))?;
            if distinct {
                touch_content(
                    &dir.join("src/main.rs"),
                    &format!("student {i} {}", std::process::id()),
                )?;
            }
            dirs.push(dir.to_string_lossy().into_owned());
        }
        let summary = scratch(&format!("summary-{what}"));
        let summary = summary.to_string_lossy().into_owned();
        let mut args = vec!["grade", "ex2", "-q", "--summary", &summary];
        args.extend(dirs.iter().map(String::as_str));
        progress(&format!("grade ex2 over {count} submissions ({what})"));
        let seconds = timed(&args, 0)?;
        out.push(BenchFigure {
            name: format!("batch/throughput/{what}/{count}"),
            value: count as f64 / seconds * 60.0,
            unit: "submissions/min".into(),
        });
    }
    let _ = std::fs::remove_dir_all(scratch(""));
    Ok(out)
}
