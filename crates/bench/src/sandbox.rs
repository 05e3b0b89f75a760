//! What the sandbox (`kata_sandbox::sandbox`) costs each child, for `harness bench`:
//!
//! - `sandbox/setup`: building and enforcing a run's Landlock ruleset (opening each allowed
//!   path, `landlock_create_ruleset`, `add_rule`s, `restrict_self`), in a fresh thread, less
//!   the cost of the thread alone;
//! - `sandbox/launch/none` and `sandbox/launch/landlock`: a whole `harness __contain -- true`,
//!   without and with the run's rules (process start, limits, sandbox, exec);
//! - `sandbox/launch/netns`: the same inside a fresh user and network namespace
//!   (`unshare -rn harness __contain …`), the extra that would also close UDP and every other socket on kernels
//!   whose Landlock predates UDP rules; left out where `unshare` is missing or refused.

use super::{median_seconds, BenchFigure};
use anyhow::Context;
use kata_sandbox::contain::{self, Limits};
use kata_sandbox::sandbox;
use std::path::Path;
use std::process::{Command, Stdio};

/// Repetitions per figure (the median is printed).
const REPETITIONS: usize = 21;

fn ms(name: &str, seconds: f64) -> BenchFigure {
    BenchFigure {
        name: name.to_string(),
        value: seconds * 1e3,
        unit: "ms".to_string(),
    }
}

fn quiet(mut command: Command) -> anyhow::Result<()> {
    let status = command
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()?;
    anyhow::ensure!(status.success(), "{command:?} failed: {status}");
    Ok(())
}

/// The figures above.
pub fn figures(progress: &dyn Fn(&str)) -> anyhow::Result<Vec<BenchFigure>> {
    progress("sandbox setup per child");
    let info = sandbox::in_force();
    anyhow::ensure!(
        info.enforced(),
        "no Landlock on this kernel: nothing to measure"
    );
    let run_dir = std::env::temp_dir();
    let truth = Path::new("/bin/true");
    let rules = sandbox::run_rules(truth, &run_dir);
    let thread = median_seconds(REPETITIONS, || {
        let _ = std::thread::spawn(|| ()).join();
    });
    let setup = median_seconds(REPETITIONS, || {
        let rules = rules.clone();
        let _ = std::thread::spawn(move || sandbox::apply(&rules)).join();
    });
    let mut figures = vec![ms("sandbox/setup", (setup - thread).max(0.0))];

    let launcher = contain::launcher().context("locating the harness binary")?;
    let limits = Limits::default();
    let launch = |name: &str, make: &dyn Fn() -> Command| -> anyhow::Result<BenchFigure> {
        quiet(make())?;
        let seconds = median_seconds(REPETITIONS, || {
            let _ = quiet(make());
        });
        Ok(ms(name, seconds))
    };
    figures.push(launch("sandbox/launch/none", &|| {
        contain::command(&launcher, truth, limits)
    })?);
    figures.push(launch("sandbox/launch/landlock", &|| {
        sandbox::command(&launcher, truth.as_os_str(), limits, &rules)
    })?);
    // The namespace is an extra: where unprivileged user namespaces are refused (AppArmor on
    // Ubuntu 24.04), there is no figure.
    let unshare = Path::new("/usr/bin/unshare");
    let netns = launch("sandbox/launch/netns", &|| {
        // The namespace first (writing its uid map needs /proc, which the rules keep
        // read-only), then the sandbox inside it.
        let inner = sandbox::command(&launcher, truth.as_os_str(), limits, &rules);
        let mut command = Command::new(unshare);
        command
            .arg("-rn")
            .arg("--")
            .arg(inner.get_program())
            .args(inner.get_args());
        command
    });
    figures.extend(netns.ok());
    Ok(figures)
}
