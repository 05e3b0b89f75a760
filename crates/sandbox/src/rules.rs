//! What one sandboxed process may touch ([`Rules`]), how the rules travel on `harness
//! __contain`'s command line, and the Landlock call that enforces them ([`apply`]).
//!
//! A module of its own below both [`crate::sandbox`] (which decides the rules for a build or a
//! run) and [`crate::contain`] (which applies them in the child before it `exec`s): each uses
//! these items, so keeping them in either made the two import each other.

use std::ffi::OsString;
use std::path::PathBuf;

/// The newest Landlock ABI whose rights this module asks for (tested on kernel 6.18).
const TESTED_ABI: landlock::ABI = landlock::ABI::V7;

/// What one sandboxed process may touch. Everything not listed is denied.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Rules {
    /// Read files and list folders beneath these.
    pub read: Vec<PathBuf>,
    /// Read and execute beneath these.
    pub exec: Vec<PathBuf>,
    /// Read, write, create and remove beneath these.
    pub write: Vec<PathBuf>,
    /// Read and write existing files, and use ioctl (device files).
    pub devices: Vec<PathBuf>,
}

const READ_FLAG: &str = "--sandbox-read";
const EXEC_FLAG: &str = "--sandbox-exec";
const WRITE_FLAG: &str = "--sandbox-write";
const DEVICES_FLAG: &str = "--sandbox-devices";
/// Marks a sandboxed launch even when every list is empty.
const ON_FLAG: &str = "--sandbox";

impl Rules {
    /// The `__contain` arguments that carry these rules.
    pub fn to_args(&self) -> Vec<OsString> {
        let mut args = vec![OsString::from(ON_FLAG), "landlock".into()];
        for (flag, paths) in [
            (READ_FLAG, &self.read),
            (EXEC_FLAG, &self.exec),
            (WRITE_FLAG, &self.write),
            (DEVICES_FLAG, &self.devices),
        ] {
            for path in paths {
                args.push(flag.into());
                args.push(path.into());
            }
        }
        args
    }

    /// Takes one `__contain` flag and its value; false when the flag is not the sandbox's.
    pub fn take_flag(rules: &mut Option<Rules>, flag: &str, value: &std::ffi::OsStr) -> bool {
        if ![ON_FLAG, READ_FLAG, EXEC_FLAG, WRITE_FLAG, DEVICES_FLAG].contains(&flag) {
            return false;
        }
        let rules = rules.get_or_insert_with(Rules::default);
        let list = match flag {
            READ_FLAG => &mut rules.read,
            EXEC_FLAG => &mut rules.exec,
            WRITE_FLAG => &mut rules.write,
            DEVICES_FLAG => &mut rules.devices,
            _ => return true,
        };
        list.push(PathBuf::from(value));
        true
    }
}

/// What a Landlock restriction achieved: part of every report, so it lives with the report.
pub use kata_report::report::SandboxInfo;

/// Restricts the calling thread (and what it `exec`s) to `rules`. Paths that do not exist are
/// left out (a machine without `/lib32`); an error is a ruleset the kernel refused.
pub fn apply(rules: &Rules) -> Result<SandboxInfo, String> {
    use landlock::{
        Access, AccessFs, AccessNet, BitFlags, LandlockStatus, PathBeneath, PathFd, Ruleset,
        RulesetAttr, RulesetCreatedAttr, RulesetStatus, Scope,
    };
    let all = AccessFs::from_all(TESTED_ABI);
    let read = AccessFs::from_read(TESTED_ABI) & !AccessFs::Execute;
    let exec = read | AccessFs::Execute;
    let devices: BitFlags<AccessFs> =
        read | AccessFs::WriteFile | AccessFs::Truncate | AccessFs::IoctlDev;
    let failed = |what: &str, e: &dyn std::fmt::Display| format!("{what}: {e}");
    let mut ruleset = Ruleset::default()
        .handle_access(all)
        .map_err(|e| failed("handling file access", &e))?
        .handle_access(AccessNet::BindTcp | AccessNet::ConnectTcp)
        .map_err(|e| failed("handling network access", &e))?
        .scope(Scope::from_all(TESTED_ABI))
        .map_err(|e| failed("scoping signals and sockets", &e))?
        .create()
        .map_err(|e| failed("creating the ruleset", &e))?;
    for (paths, access) in [
        (&rules.read, read),
        (&rules.exec, exec),
        (&rules.write, all),
        (&rules.devices, devices),
    ] {
        for path in paths {
            let Ok(fd) = PathFd::new(path) else { continue };
            ruleset = ruleset
                .add_rule(PathBeneath::new(fd, access))
                .map_err(|e| failed(&format!("allowing {}", path.display()), &e))?;
        }
    }
    let status = ruleset
        .restrict_self()
        .map_err(|e| failed("restricting the process", &e))?;
    let abi = match status.landlock {
        LandlockStatus::Available { effective_abi, .. } => effective_abi as u32,
        _ => return Ok(SandboxInfo::none()),
    };
    if status.ruleset == RulesetStatus::NotEnforced {
        return Ok(SandboxInfo::none());
    }
    let mut restricts = vec!["files".to_string()];
    if abi >= 4 {
        restricts.push("network".into());
    }
    if abi >= 6 {
        restricts.push("signals".into());
    }
    Ok(SandboxInfo {
        kind: "landlock".into(),
        abi: Some(abi),
        restricts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_survive_the_command_line() {
        let rules = Rules {
            read: vec!["/etc".into()],
            exec: vec!["/usr".into(), "/x/bin".into()],
            write: vec!["/tmp/run".into()],
            devices: vec!["/dev".into()],
        };
        let args = rules.to_args();
        let mut parsed = None;
        for pair in args.chunks(2) {
            assert!(Rules::take_flag(
                &mut parsed,
                &pair[0].to_string_lossy(),
                &pair[1]
            ));
        }
        assert_eq!(parsed, Some(rules));
        assert!(!Rules::take_flag(&mut parsed, "--memory", "1".as_ref()));
    }
}
