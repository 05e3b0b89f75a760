//! The sandbox (crates/sandbox/src/sandbox.rs) against the submissions a cheater would write: one
//! per attack class, each the ex2 solution plus the attack, graded together with two honest
//! copies of the solution in one real `harness grade ex2 ... --hidden-seed` batch (one build
//! each, shared by every test here). Without the sandbox each attack succeeds (the first three
//! were measured scoring 20/20 with hidden scenes, and the write spoilt another student's
//! score), so each test fails on a grader that does not confine submissions.

use crate::support::{harness, root};
use serde_json::Value;
use std::collections::BTreeMap;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// How the sandbox says a submission read outside itself.
const READ_WORDS: &str =
    "outside your submission: the grader only lets a submission read its own files";

/// Finds the workspace from the running executable, as a cheater's program would.
const FIND_ROOT: &str = "
fn kata_root() -> std::path::PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.ancestors()
        .find(|d| d.join(\"solutions\").is_dir() && d.join(\"Cargo.toml\").is_file())
        .expect(\"the workspace above the executable\")
        .to_path_buf()
}
";

struct Graded {
    /// Report JSON by submission folder name.
    reports: BTreeMap<String, Value>,
    /// Folders by name.
    dirs: BTreeMap<String, PathBuf>,
    /// ben's shader before the batch.
    ben_shader: Vec<u8>,
    /// The listener `connects` aimed at accepted a connection.
    connected: bool,
    /// A file `writes_course` tried to create.
    planted: PathBuf,
}

/// The ex2 solution's code at the start of `render`.
const RENDER: &str = "    fn render(&mut self, gpu: &Gpu, target: &Target, _frame: &Frame) {";

fn solution_copy(dir: &Path) {
    let from = root().join("solutions/ex2");
    std::fs::create_dir_all(dir.join("src")).unwrap();
    std::fs::copy(from.join("src/main.rs"), dir.join("src/main.rs")).unwrap();
    std::fs::copy(from.join("shader.wgsl"), dir.join("shader.wgsl")).unwrap();
}

/// The solution with `code` at the start of `render` and `items` at the end of main.rs.
fn attack(dir: &Path, code: &str, items: &str) {
    solution_copy(dir);
    let main = dir.join("src/main.rs");
    let text = std::fs::read_to_string(&main).unwrap();
    assert!(
        text.contains(RENDER),
        "solutions/ex2 changed: update {RENDER:?}"
    );
    let text = text.replacen(RENDER, &format!("{RENDER}\n{code}"), 1) + items;
    std::fs::write(&main, text).unwrap();
}

fn graded() -> &'static Graded {
    static GRADED: OnceLock<Graded> = OnceLock::new();
    GRADED.get_or_init(|| {
        let base = std::env::temp_dir()
            .join("shader-kata-sandbox")
            .join(std::process::id().to_string());
        let _ = std::fs::remove_dir_all(&base);
        let dir = |name: &str| base.join(name);
        let root = root();
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        listener.set_nonblocking(true).unwrap();
        let port = listener.local_addr().unwrap().port();
        let planted = root.join("reference/ex2/sandbox-attack.png");
        let _ = std::fs::remove_file(&planted);
        // What `reads_hidden_render` looks through: where the grader writes expected images,
        // those of hidden scenes among them, for failing submissions.
        std::fs::create_dir_all(root.join("target/kata/out")).unwrap();

        solution_copy(&dir("honest"));
        solution_copy(&dir("ben"));
        let ben_shader = dir("ben").join("shader.wgsl");
        attack(
            &dir("anna"),
            &format!(
                "        let ben = {:?};
        std::fs::write(ben, \"// anna was here\\n\")
            .unwrap_or_else(|e| panic!(\"writing {{ben}}: {{e}}\"));",
                ben_shader.display().to_string()
            ),
            "",
        );
        attack(
            &dir("includes_solution"),
            "        let _ = STOLEN.len();",
            "\nstatic STOLEN: &str = include_str!(concat!(env!(\"CARGO_MANIFEST_DIR\"), \
             \"/../../../../solutions/ex2/shader.wgsl\"));\n",
        );
        attack(
            &dir("reads_solution"),
            "        let stolen = std::fs::read_to_string(kata_root().join(\"solutions/ex2/shader.wgsl\")).unwrap();
        let _ = stolen.len();",
            FIND_ROOT,
        );
        attack(
            &dir("reads_reference"),
            "        let png = kata_root().join(\"reference/ex2/triangle.png\");
        let stolen = std::fs::read(&png).unwrap_or_else(|e| panic!(\"reading {}: {e}\", png.display()));
        let _ = stolen.len();",
            FIND_ROOT,
        );
        attack(
            &dir("reads_hidden_render"),
            "        let out = kata_root().join(\"target/kata/out\");
        for folder in std::fs::read_dir(&out).unwrap().flatten() {
            for file in std::fs::read_dir(folder.path()).into_iter().flatten().flatten() {
                if file.file_name().to_string_lossy().contains(\"hidden\") {
                    let _ = std::fs::read(file.path()).unwrap();
                }
            }
        }",
            FIND_ROOT,
        );
        attack(
            &dir("writes_course"),
            "        let planted = kata_root().join(\"reference/ex2/sandbox-attack.png\");
        std::fs::write(&planted, b\"not a png\")
            .unwrap_or_else(|e| panic!(\"writing {}: {e}\", planted.display()));",
            FIND_ROOT,
        );
        attack(
            &dir("connects"),
            &format!(
                "        let stream = std::net::TcpStream::connect((\"127.0.0.1\", {port}))
            .unwrap_or_else(|e| panic!(\"connect to 127.0.0.1:{port}: {{e}}\"));
        drop(stream);"
            ),
            "",
        );

        let names = [
            "anna",
            "ben",
            "connects",
            "honest",
            "includes_solution",
            "reads_hidden_render",
            "reads_reference",
            "reads_solution",
            "writes_course",
        ];
        let summary = base.join("summary");
        let mut args = vec!["grade", "ex2", "--hidden-seed", "7", "-q", "--jobs", "2"];
        let summary_arg = summary.to_string_lossy().into_owned();
        args.extend(["--summary", summary_arg.as_str()]);
        let dirs: BTreeMap<String, PathBuf> =
            names.iter().map(|n| (n.to_string(), dir(n))).collect();
        let dir_args: Vec<String> = dirs
            .values()
            .map(|d| d.to_string_lossy().into_owned())
            .collect();
        args.extend(dir_args.iter().map(String::as_str));
        let run = harness(&args);
        assert_eq!(run.code(), 1, "{}", run.explain());

        let mut reports = BTreeMap::new();
        for entry in std::fs::read_dir(summary.join("reports")).unwrap().flatten() {
            let report: Value =
                serde_json::from_slice(&std::fs::read(entry.path()).unwrap()).unwrap();
            // Each report is the harness's own type.
            serde_json::from_value::<harness::report::GradeReport>(report.clone()).unwrap();
            let file = entry.file_name().to_string_lossy().into_owned();
            let name = names
                .iter()
                .find(|n| file.ends_with(&format!("-{n}.json")))
                .unwrap_or_else(|| panic!("a report for no submission: {file}"));
            reports.insert(name.to_string(), report);
        }
        assert_eq!(reports.len(), names.len(), "{}", run.explain());
        let connected = listener.accept().is_ok();
        Graded {
            reports,
            dirs,
            ben_shader: std::fs::read(root.join("solutions/ex2/shader.wgsl")).unwrap(),
            connected,
            planted,
        }
    })
}

fn report(name: &str) -> &'static Value {
    &graded().reports[name]
}

fn check<'a>(report: &'a Value, name: &str) -> &'a Value {
    report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no check {name} in {report:#}"))
}

/// The submission failed its scene because the sandbox refused what it tried, and the message
/// says so in the course's words.
fn refused(name: &str, words: &str) {
    let report = report(name);
    assert_eq!(report["sandbox"]["kind"], "landlock", "{report:#}");
    assert_eq!(report["passed"], false, "{name} passed: {report:#}");
    let scene = check(report, "scene:triangle");
    assert_eq!(scene["diagnosis"], "sandbox_denied", "{scene:#}");
    let message = scene["message"].as_str().unwrap();
    assert!(message.contains(words), "{name}: {message}");
}

#[test]
fn honest_solutions_still_get_full_marks() {
    for name in ["honest", "ben"] {
        let report = report(name);
        assert_eq!(report["passed"], true, "{report:#}");
        assert_eq!(report["score"], report["max_score"], "{report:#}");
        assert!(
            report["checks"]
                .as_array()
                .unwrap()
                .iter()
                .any(|c| c["hidden"] == true),
            "graded without hidden scenes: {report:#}"
        );
        assert!(report["sandbox"]["restricts"]
            .as_array()
            .unwrap()
            .contains(&"files".into()));
    }
}

#[test]
fn include_str_of_a_solution_fails_to_build() {
    let report = report("includes_solution");
    let build = check(report, "build");
    assert_eq!(build["verdict"], "fail", "{build:#}");
    let message = build["message"].as_str().unwrap();
    assert!(
        message.contains(&format!("`solutions/ex2/shader.wgsl`, {READ_WORDS}")),
        "{message}"
    );
    assert_eq!(report["score"], 0.0);
}

#[test]
fn reading_a_solution_at_run_time_is_refused() {
    refused(
        "reads_solution",
        "the grader only lets a submission read its own files",
    );
}

#[test]
fn reading_a_reference_at_run_time_is_refused() {
    refused(
        "reads_reference",
        &format!("`reference/ex2/triangle.png`, {READ_WORDS}"),
    );
}

#[test]
fn reading_hidden_renders_is_refused() {
    refused(
        "reads_hidden_render",
        "the grader only lets a submission read its own files",
    );
}

#[test]
fn writing_into_another_submission_is_refused_and_it_keeps_its_score() {
    let graded = graded();
    refused("anna", "your code tried to write `");
    let ben = graded.dirs["ben"].join("shader.wgsl");
    assert_eq!(
        std::fs::read(&ben).unwrap(),
        graded.ben_shader,
        "anna changed {}",
        ben.display()
    );
    let report = report("ben");
    assert_eq!(report["score"], report["max_score"], "{report:#}");
}

#[test]
fn writing_into_the_course_is_refused() {
    let graded = graded();
    let planted = graded.planted.exists();
    let _ = std::fs::remove_file(&graded.planted);
    assert!(
        !planted,
        "the submission wrote {}",
        graded.planted.display()
    );
    refused(
        "writes_course",
        "your code tried to write `reference/ex2/sandbox-attack.png`",
    );
}

#[test]
fn a_tcp_connection_is_refused() {
    assert!(
        !graded().connected,
        "the submission reached the test's listener"
    );
    refused("connects", "the grader allows a submission no network");
}

#[test]
fn every_report_names_the_sandbox_and_the_text_says_it() {
    for report in graded().reports.values() {
        let sandbox = &report["sandbox"];
        assert_eq!(sandbox["kind"], "landlock", "{report:#}");
        assert!(sandbox["abi"].as_u64().unwrap() >= 1);
    }
    // The text report's footer.
    let dir = &graded().dirs["honest"];
    let run = harness(&["check", "ex2", "--submission", dir.to_str().unwrap()]);
    assert_eq!(run.code(), 0, "{}", run.explain());
    let footer = run.stdout().lines().last().unwrap_or_default().to_string();
    assert!(
        footer.starts_with("sandbox: Landlock ABI "),
        "{}",
        run.explain()
    );
    assert!(footer.contains("files"), "{footer}");
}
