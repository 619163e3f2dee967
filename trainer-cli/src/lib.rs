//! skyharvest's native trainer and command line, as a library so that benchmarks and tests can
//! reach its parts; `main.rs` only parses the flags and calls [`commands::run`]. The learning
//! code it runs is the `skyharvest-trainer` library's (re-exported as [`distil`], [`evaluate`]
//! and the learning modules of [`train`]).

pub mod cli;
pub mod commands;
pub mod io;
pub mod pages;
pub mod policies;
pub mod recipe;
pub mod report;
pub mod sweep;
pub mod train;

pub use skyharvest_trainer::{distil, evaluate};

/// The commit of the code that makes a policy file, for its provenance: `SKYHARVEST_COMMIT`
/// when it was set at build time, else the project's commit as git sees it in the current
/// folder (`git rev-parse --short=12 HEAD`, `-dirty` appended when a tracked file differs
/// from it), else `unknown` (no git, or not in a repository). Asked once per process.
pub fn build_commit() -> &'static str {
    static COMMIT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    COMMIT.get_or_init(|| match option_env!("SKYHARVEST_COMMIT") {
        Some(c) => c.to_string(),
        None => git_commit().unwrap_or_else(|| "unknown".to_string()),
    })
}

/// `git rev-parse --short=12 HEAD` in the current folder, with `-dirty` when
/// `git status --porcelain --untracked-files=no` lists a change; `None` when git cannot say.
fn git_commit() -> Option<String> {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .stderr(std::process::Stdio::null())
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let head = git(&["rev-parse", "--short=12", "HEAD"]).filter(|h| !h.is_empty())?;
    let dirty = git(&["status", "--porcelain", "--untracked-files=no"])?;
    Some(if dirty.is_empty() {
        head
    } else {
        format!("{head}-dirty")
    })
}

/// The command line this process was started with, for provenance.
pub fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

/// The provenance every policy file this binary writes carries (train, distil, ensemble): the
/// command that made it (`command`, usually [`command_line`]), the commit the binary was built
/// from (`commit`, see [`build_commit`]) and the CPU that wrote it (`cpu`, see
/// [`train::machine::cpu_features`]). Callers add their own training facts to the map.
pub fn provenance_meta(command: &str) -> std::collections::BTreeMap<String, String> {
    std::collections::BTreeMap::from([
        ("command".to_string(), command.to_string()),
        ("commit".to_string(), build_commit().to_string()),
        ("cpu".to_string(), train::machine::cpu_features()),
    ])
}

/// The allocator of the unit tests (the binary's, see `main.rs`; a program that links this
/// library chooses its own, e.g. the fuzz harness its counting one).
#[cfg(test)]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[cfg(test)]
mod tests {
    #[test]
    fn provenance_names_the_command_the_commit_and_the_cpu() {
        let meta = super::provenance_meta("trainer-cli train --name x");
        assert_eq!(
            meta.keys().map(String::as_str).collect::<Vec<_>>(),
            ["command", "commit", "cpu"]
        );
        assert_eq!(meta["command"], "trainer-cli train --name x");
        assert_eq!(meta["commit"], super::build_commit());
        assert_eq!(meta["cpu"], super::train::machine::cpu_features());
    }

    #[test]
    fn the_commit_is_the_one_git_sees_here() {
        let commit = super::build_commit();
        let head = std::process::Command::new("git")
            .args(["rev-parse", "--short=12", "HEAD"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
        match (option_env!("SKYHARVEST_COMMIT"), head) {
            (Some(set), _) => assert_eq!(commit, set),
            (None, Some(head)) => {
                assert!(
                    commit == head || commit == format!("{head}-dirty"),
                    "{commit} against git's {head}"
                );
                assert_eq!(head.len(), 12);
                assert!(head.chars().all(|c| c.is_ascii_hexdigit()), "{head}");
            }
            (None, None) => assert_eq!(commit, "unknown"),
        }
    }
}
