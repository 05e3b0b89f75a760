//! The GitHub Classroom workflow template: its grading step is a script, and this test runs that
//! same script, then reads what it publishes as the reporter would.

use crate::support::root;
use std::process::Command;

#[test]
fn the_classroom_workflow_grading_step_publishes_a_result() {
    let workflow = std::fs::read_to_string(root().join(".github/workflows/classroom.yml")).unwrap();
    assert!(
        workflow.contains("run: bash .github/classroom/grade.sh"),
        "the workflow runs the script"
    );
    assert!(workflow.contains("KATA_RESULTS: ${{ steps.kata.outputs.result }}"));

    // One folder per test process: two checkouts tested at once on one machine must not share it.
    let dir = std::env::temp_dir().join(format!("shader-kata-classroom-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let result = dir.join("result.json");
    let github_output = dir.join("github_output");
    let output = Command::new("bash")
        .arg(root().join(".github/classroom/grade.sh"))
        .arg(&result)
        .env("GITHUB_OUTPUT", &github_output)
        .env_remove("KATA_HIDDEN_SEED")
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "grade.sh failed: {}\n{}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    // The stubs as shipped: a failing grade, not a grader failure.
    let object: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&result).unwrap()).unwrap();
    assert_eq!(object["version"], 1);
    assert_eq!(object["status"], "fail");
    assert!(object["max_score"].as_f64().unwrap() >= 30.0, "{object:#}");
    let published = std::fs::read_to_string(&github_output).unwrap();
    let encoded = published
        .trim()
        .strip_prefix("result=")
        .expect("a result= line");
    let decoded = Command::new("base64")
        .arg("-d")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .and_then(|mut child| {
            use std::io::Write;
            child.stdin.take().unwrap().write_all(encoded.as_bytes())?;
            child.wait_with_output()
        })
        .unwrap();
    let again: serde_json::Value = serde_json::from_slice(&decoded.stdout).unwrap();
    assert_eq!(again, object, "the step output decodes to the same object");
}
