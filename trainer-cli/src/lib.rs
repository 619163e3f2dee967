//! skyharvest's native trainer and command line, as a library so that benchmarks and tests can
//! reach its parts; `main.rs` only parses the flags and calls [`commands::run`].

pub mod cli;
pub mod commands;
pub mod distil;
pub mod evaluate;
pub mod io;
pub mod pages;
pub mod policies;
pub mod recipe;
pub mod report;
pub mod sweep;
pub mod train;

/// The commit this binary was built from (`SKYHARVEST_COMMIT` at build time), for the
/// provenance written into policy files; `unknown` when it was not set.
pub fn build_commit() -> &'static str {
    option_env!("SKYHARVEST_COMMIT").unwrap_or("unknown")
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
}
