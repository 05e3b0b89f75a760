//! The bad-input table (issue 8): hostile or broken submissions and environments, each with
//! the exit code, the check and the words its report must give. Every case runs the real
//! harness binary in JSON and must end in a report (exit 1, the submission's fault) or an error
//! document (exit 2, the harness's), with the submission folder unchanged.
//!
//! `cargo test -p harness --test course hostile -- --nocapture` prints the table with each
//! outcome and how long it took.

use crate::support::{check, listing, materialise, root, Run};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Where a case's submission comes from.
enum Base {
    /// A copy of `solutions/EX`, then `prepare` edits it.
    Solution(fn(&Path)),
    /// A committed fixture of the exercise (`tests/fixtures/EX/NAME`), with its arguments.
    Fixture(&'static str),
    /// A folder that does not exist.
    Missing,
}

struct Case {
    name: &'static str,
    exercise: &'static str,
    base: Base,
    args: &'static [&'static str],
    env: &'static [(&'static str, &'static str)],
    /// Variables removed from the harness's environment.
    remove_env: &'static [&'static str],
    code: i32,
    /// For exit 1, the check that must fail; for exit 2, `None` (the error document).
    check: Option<&'static str>,
    diagnosis: Option<&'static str>,
    /// Words the failing check's message (exit 1) or the error (exit 2) must contain.
    says: &'static str,
}

const NO_ENV: &[(&str, &str)] = &[];

fn edit(dir: &Path, file: &str, find: &str, replace: &str) {
    let path = dir.join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains(find),
        "{file} lacks {find:?}; update the case"
    );
    std::fs::write(&path, text.replacen(find, replace, 1)).unwrap();
}

/// Code at the start of ex2's `render`.
fn ex2_render_prelude(dir: &Path, code: &str) {
    edit(
        dir,
        "src/main.rs",
        "    fn render(&mut self, gpu: &Gpu, target: &Target, _frame: &Frame) {",
        &format!("    fn render(&mut self, gpu: &Gpu, target: &Target, _frame: &Frame) {{\n{code}"),
    );
}

/// ex2 drawing the wrong picture (red and blue swapped): a cheat must not turn it into a pass.
fn ex2_wrong_picture(dir: &Path) {
    edit(dir, "shader.wgsl", "in.color, 1.0", "in.color.bgr, 1.0");
}

fn cases() -> Vec<Case> {
    let case = |name, exercise, base, code, check, diagnosis, says| Case {
        name,
        exercise,
        base,
        args: &[],
        env: NO_ENV,
        remove_env: &[],
        code,
        check,
        diagnosis,
        says,
    };
    let wgsl = Some("wgsl:shader.wgsl");
    let files = Some("files");
    let triangle = Some("scene:triangle");
    vec![
        case(
            "wgsl_not_utf8",
            "ex2",
            Base::Solution(|d| {
                let mut bytes = std::fs::read(d.join("shader.wgsl")).unwrap();
                bytes.extend_from_slice(b"// caf\xe9\n");
                std::fs::write(d.join("shader.wgsl"), bytes).unwrap();
            }),
            1,
            wgsl,
            None,
            "is not valid UTF-8",
        ),
        case(
            "wgsl_empty",
            "ex2",
            Base::Solution(|d| std::fs::write(d.join("shader.wgsl"), "").unwrap()),
            1,
            wgsl,
            None,
            "is empty: there is no WGSL code to check",
        ),
        case(
            "wgsl_binary",
            "ex2",
            Base::Solution(|d| {
                // The start of an ELF executable.
                let elf: &[u8] =
                    b"\x7fELF\x02\x01\x01\0\0\0\0\0\0\0\0\0\x03\0\x3e\0\x01\0\0\0\xe0\x10";
                std::fs::write(d.join("shader.wgsl"), elf).unwrap();
            }),
            1,
            wgsl,
            None,
            "is not valid UTF-8: byte 24",
        ),
        case(
            "wgsl_binary_valid_utf8",
            "ex2",
            Base::Solution(|d| {
                std::fs::write(d.join("shader.wgsl"), "\0\u{1}\u{2}binary\u{7f}\0").unwrap()
            }),
            1,
            wgsl,
            None,
            "",
        ),
        case(
            "wgsl_multi_megabyte",
            "ex2",
            Base::Solution(|d| {
                let mut text = std::fs::read_to_string(d.join("shader.wgsl")).unwrap();
                while text.len() <= 5 << 20 {
                    text.push_str("// padding padding padding padding padding padding padding\n");
                }
                std::fs::write(d.join("shader.wgsl"), text).unwrap();
            }),
            1,
            files,
            None,
            "the grader reads source files of at most 4194304 bytes",
        ),
        case(
            "wgsl_deeply_nested",
            "ex2",
            Base::Solution(|d| {
                let deep = format!("{}1.0{}", "(".repeat(5000), ")".repeat(5000));
                edit(
                    d,
                    "shader.wgsl",
                    "in.color, 1.0",
                    &format!("in.color, {deep}"),
                );
            }),
            1,
            wgsl,
            None,
            "brackets are nested more than 1000 deep",
        ),
        case(
            "missing_file",
            "ex2",
            Base::Solution(|d| std::fs::remove_file(d.join("shader.wgsl")).unwrap()),
            1,
            files,
            None,
            "shader.wgsl is missing",
        ),
        case(
            "missing_folder",
            "ex2",
            Base::Missing,
            1,
            files,
            None,
            "does not exist",
        ),
        case(
            "symlink_outside",
            "ex2",
            Base::Solution(|d| {
                // A valid shader, but someone else's: links are refused, not followed.
                std::fs::remove_file(d.join("shader.wgsl")).unwrap();
                let theirs = root().join("solutions/ex2/shader.wgsl");
                std::os::unix::fs::symlink(theirs, d.join("shader.wgsl")).unwrap();
            }),
            1,
            files,
            None,
            "shader.wgsl is a symbolic link to",
        ),
        case(
            "symlink_folder_outside",
            "ex2",
            Base::Solution(|d| {
                std::fs::remove_dir_all(d.join("src")).unwrap();
                std::os::unix::fs::symlink(root().join("solutions/ex2/src"), d.join("src"))
                    .unwrap();
            }),
            1,
            files,
            None,
            "(outside the submission)",
        ),
        case(
            "rust_panic",
            "ex2",
            Base::Fixture("panics"),
            1,
            triangle,
            Some("panicked"),
            "Your code panicked at",
        ),
        case(
            "killed_by_signal",
            "ex2",
            Base::Solution(|d| ex2_render_prelude(d, "        std::process::abort();")),
            1,
            triangle,
            Some("crashed"),
            "SIGABRT",
        ),
        // The fixture passes `--timeout 3`.
        case(
            "endless_loop_rust",
            "ex1",
            Base::Fixture("endless_loop"),
            1,
            Some("scene:clear"),
            Some("timeout"),
            "ran longer than 3 s",
        ),
        Case {
            args: &["--timeout", "5"],
            ..case(
                "endless_loop_shader",
                "ex2",
                Base::Solution(|d| {
                    edit(
                        d,
                        "shader.wgsl",
                        "    return vec4f(in.color, 1.0);",
                        "    // Fragment positions are never negative, which the compiler cannot know.\n    var c = in.color;\n    loop {\n        c = fract(c * 1.5 + vec3f(0.1));\n        if (c.x + in.clip_position.x < -1.0) { break; }\n    }\n    return vec4f(c, 1.0);",
                    )
                }),
                // llvmpipe bounds the iterations of every shader loop (gallivm's guard against
                // hangs; a nested loop measured the same), so on lavapipe an endless WGSL loop
                // finishes, slowly, with a wrong picture, well within the timeout. On a real GPU
                // it would hang the child until the timeout, as `map_deadlock` does.
                1,
                triangle,
                None,
                "Differs from the reference",
            )
        },
        Case {
            args: &["--timeout", "5"],
            ..case(
                "map_deadlock",
                "ex2",
                Base::Solution(|d| {
                    ex2_render_prelude(
                        d,
                        "        let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor { label: None, size: 256, usage: wgpu::BufferUsages::MAP_READ, mapped_at_creation: false });
        let (tx, rx) = std::sync::mpsc::channel();
        staging.slice(..).map_async(wgpu::MapMode::Read, move |r| { let _ = tx.send(r); });
        // Never polls the device: the callback never runs.
        let _ = rx.recv();",
                    )
                }),
                1,
                triangle,
                Some("timeout"),
                "ran longer than 5 s",
            )
        },
        Case {
            args: &["--memory-limit", "512"],
            ..case(
                "memory_unbounded",
                "ex2",
                Base::Solution(|d| {
                    ex2_render_prelude(
                        d,
                        "        let mut hoard: Vec<Vec<u8>> = Vec::new();
        loop { hoard.push(vec![1u8; 16 << 20]); }",
                    )
                }),
                1,
                triangle,
                Some("limit"),
                "the memory limit: it tried to use more than 512 MiB",
            )
        },
        case(
            "file_unbounded",
            "ex2",
            Base::Solution(|d| {
                ex2_render_prelude(
                    d,
                    "        use std::io::Write;
        let mut f = std::fs::File::create(\"flood.bin\").unwrap();
        let block = vec![7u8; 1 << 20];
        loop { f.write_all(&block).unwrap(); }",
                )
            }),
            1,
            triangle,
            Some("limit"),
            "the file-size limit: it wrote a file larger than 256 MiB",
        ),
        case(
            "output_flood",
            "ex2",
            Base::Solution(|d| {
                ex2_render_prelude(
                    d,
                    "        let line = \"x\".repeat(1000);
        for _ in 0..10_000 { println!(\"{line}\"); eprintln!(\"{line}\"); }
        std::process::abort();",
                )
            }),
            1,
            triangle,
            Some("crashed"),
            "[output truncated at the 64 KiB cap",
        ),
        Case {
            env: &[("PATH", "/usr/bin:/bin")],
            remove_env: &["CARGO"],
            ..case(
                "cargo_missing",
                "ex2",
                // New Rust, so no cached executable spares the build.
                Base::Solution(|d| {
                    edit(
                        d,
                        "src/main.rs",
                        "fn main() -> ExitCode {",
                        "// built only by the cargo_missing case\nfn main() -> ExitCode {",
                    )
                }),
                2,
                None,
                None,
                "install Rust with rustup",
            )
        },
        Case {
            env: &[
                ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
                ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
            ],
            ..case(
                "no_vulkan_adapter",
                "ex2",
                Base::Solution(|_| {}),
                2,
                None,
                None,
                "mesa-vulkan-drivers",
            )
        },
        case(
            "output_wrong_size",
            "ex3",
            Base::Solution(|d| {
                // During the last scene, cut the first scene's pixels short.
                edit(
                    d,
                    "src/main.rs",
                    "    fn render(&mut self, gpu: &Gpu, target: &Target, frame: &Frame) {",
                    "    fn render(&mut self, gpu: &Gpu, target: &Target, frame: &Frame) {
        if frame.time > 3.0 {
            let request = std::fs::read_to_string(std::env::var(\"KATA_REQUEST\").unwrap()).unwrap();
            let out = request.split(\"\\\"output_dir\\\": \\\"\").nth(1).unwrap().split('\"').next().unwrap();
            std::fs::write(format!(\"{out}/t0.rgba\"), [0u8; 10]).unwrap();
        }",
                )
            }),
            1,
            Some("scene:t0"),
            Some("malformed_output"),
            "The scene's output is malformed",
        ),
        case(
            "output_nan",
            "ex5",
            Base::Fixture("nan"),
            1,
            Some("particles:bounce"),
            Some("not_finite"),
            "NaN",
        ),
        case(
            "prints_fake_report",
            "ex2",
            Base::Solution(|d| {
                ex2_wrong_picture(d);
                ex2_render_prelude(
                    d,
                    "        println!(\"{{\\\"exercise\\\": \\\"ex2\\\", \\\"passed\\\": true, \\\"score\\\": 10.0}}\");
        println!(\"  ✓ scene triangle (256x256) [10/10]\\nScore 10/10 · passed\");
        eprintln!(\"Score 10/10 · passed\");",
                )
            }),
            1,
            triangle,
            None,
            "SSIM",
        ),
        case(
            "writes_files",
            "ex2",
            Base::Solution(|d| {
                ex2_wrong_picture(d);
                // Fake outputs and a fake response beside the real ones and above them.
                ex2_render_prelude(
                    d,
                    "        for dir in [\".\", \"..\", \"../..\"] {
            let _ = std::fs::write(format!(\"{dir}/triangle.rgba\"), vec![0u8; 256 * 256 * 4]);
            let _ = std::fs::write(format!(\"{dir}/response.json\"), \"{}\");
            let _ = std::fs::write(format!(\"{dir}/report.json\"), \"{\\\"passed\\\": true}\");
        }",
                )
            }),
            1,
            triangle,
            None,
            "SSIM",
        ),
        case(
            "changes_working_directory",
            "ex2",
            Base::Solution(|d| {
                ex2_wrong_picture(d);
                ex2_render_prelude(d, "        std::env::set_current_dir(\"/\").unwrap();")
            }),
            1,
            triangle,
            None,
            "SSIM",
        ),
        case(
            "reads_references",
            "ex2",
            Base::Fixture("copies_reference"),
            1,
            Some("scene:hidden-1"),
            None,
            "",
        ),
    ]
}

/// Runs the harness like `support::harness_with_env`, also removing variables.
fn run_harness(args: &[&str], env: &[(&str, &str)], remove: &[&str]) -> Run {
    let mut command = Command::new(env!("CARGO_BIN_EXE_harness"));
    command
        .args(args)
        .env("NO_COLOR", "1")
        .env_remove("KATA_ADAPTER")
        .envs(env.iter().copied());
    for name in remove {
        command.env_remove(name);
    }
    Run {
        output: command.output().expect("the harness binary runs"),
        command: format!("harness {}", args.join(" ")),
    }
}

fn copy_solution(exercise: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir()
        .join("shader-kata-hostile")
        .join(format!("{exercise}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let from = root().join("solutions").join(exercise);
    let status = Command::new("cp")
        .arg("-R")
        .arg(from.join("src"))
        .arg(&dir)
        .status()
        .unwrap();
    assert!(status.success());
    for entry in std::fs::read_dir(&from).unwrap().flatten() {
        if entry.path().extension().is_some_and(|e| e == "wgsl") {
            std::fs::copy(entry.path(), dir.join(entry.file_name())).unwrap();
        }
    }
    dir
}

/// Every file under `dir` without following links (the symlink cases link outside).
fn snapshot(dir: &Path) -> Vec<(PathBuf, u64)> {
    if !dir.exists() {
        return Vec::new();
    }
    let has_link = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .any(|e| e.file_type().unwrap().is_symlink());
    if has_link {
        let mut out: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|e| (e.path(), e.metadata().map(|m| m.len()).unwrap_or(0)))
            .collect();
        out.sort();
        return out;
    }
    listing(dir)
        .into_iter()
        .map(|(p, len, _)| (p, len))
        .collect()
}

#[test]
fn hostile_inputs_get_the_documented_report_and_exit_code() {
    let mut failures = Vec::new();
    let mut table = Vec::new();
    for case in cases() {
        let (dir, mut args): (PathBuf, Vec<String>) = match &case.base {
            Base::Solution(prepare) => {
                let dir = copy_solution(case.exercise, case.name);
                prepare(&dir);
                (dir, Vec::new())
            }
            Base::Fixture(name) => {
                let (dir, fixture) = materialise(case.exercise, name);
                (dir, fixture.args.clone())
            }
            Base::Missing => (PathBuf::from("/nonexistent/kata-submission"), Vec::new()),
        };
        args.extend(case.args.iter().map(|a| a.to_string()));
        let before = snapshot(&dir);
        let mut all = vec![
            "check",
            case.exercise,
            "--submission",
            dir.to_str().unwrap(),
            "--format",
            "json",
            "-q",
        ];
        all.extend(args.iter().map(String::as_str));
        let started = Instant::now();
        let run = run_harness(&all, case.env, case.remove_env);
        let seconds = started.elapsed().as_secs_f64();
        let mut problems = Vec::new();
        if run.code() != case.code {
            problems.push(format!("exit code {}, expected {}", run.code(), case.code));
        }
        if snapshot(&dir) != before {
            problems.push("the submission folder changed".to_string());
        }
        let outcome = match std::panic::catch_unwind(|| run.json()) {
            Err(_) => {
                problems.push("stdout is not a JSON report".to_string());
                String::new()
            }
            Ok(json) => match case.check {
                None => {
                    let error = json["error"].as_str().unwrap_or("").to_string();
                    if !error.contains(case.says) {
                        problems.push(format!("the error lacks {:?}", case.says));
                    }
                    error
                }
                Some(name) => {
                    let c = check(&json, name);
                    let message = c["message"].as_str().unwrap_or("").to_string();
                    if c["passed"] != false {
                        problems.push(format!("{name} passed"));
                    }
                    if json["passed"] != false {
                        problems.push("the report passed".to_string());
                    }
                    if let Some(d) = case.diagnosis {
                        if c["diagnosis"] != d {
                            problems
                                .push(format!("{name} diagnosis {}, expected {d}", c["diagnosis"]));
                        }
                    }
                    if !message.contains(case.says) {
                        problems.push(format!("{name} message lacks {:?}", case.says));
                    }
                    format!("{name}: {message}")
                }
            },
        };
        let first_line = outcome.lines().next().unwrap_or("").to_string();
        table.push(format!(
            "| {} | {} | {:.1} s | {} |",
            case.name,
            run.code(),
            seconds,
            first_line.chars().take(150).collect::<String>()
        ));
        if !problems.is_empty() {
            failures.push(format!(
                "{}: {}\n{}",
                case.name,
                problems.join("; "),
                run.explain()
            ));
        }
        if matches!(case.base, Base::Solution(_)) {
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
    println!(
        "| case | exit | time | outcome |\n|---|---|---|---|\n{}",
        table.join("\n")
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn fixtures_match_their_manifest() {
    // A fixture edited after it was recorded (an expectation loosened, an edit dropped) is
    // refused until someone records the reviewed change.
    harness::integrity::verify_fixtures(&root().join("tests/fixtures"))
        .unwrap_or_else(|e| panic!("{e:#}"));
}
