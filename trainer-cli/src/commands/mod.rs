//! One module per subcommand.

mod eval;
mod scenario;
mod simulate;

use std::fs;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use uav_core::EnvConfig;
use uav_core::config::Setting;

use crate::cli::{Cli, Command, WorldArgs};

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Scenario(a) => scenario::run(a),
    }
}

/// The environment config: the setting's, overlaid with `--config` if given.
pub fn env_config(args: &WorldArgs) -> Result<EnvConfig> {
    let setting: Setting = args.setting.into();
    let Some(path) = &args.config else { return Ok(EnvConfig::for_setting(setting)) };
    let text = fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut value: serde_json::Value = serde_json::from_str(&text).with_context(|| format!("{} is not JSON", path.display()))?;
    // Overlay the file on the setting's config so that omitted fields keep their values.
    let mut base = serde_json::to_value(EnvConfig::for_setting(setting))?;
    merge(&mut base, value.take());
    serde_json::from_value(base).with_context(|| format!("{} is not a valid environment config", path.display()))
}

fn merge(base: &mut serde_json::Value, patch: serde_json::Value) {
    match (base, patch) {
        (serde_json::Value::Object(b), serde_json::Value::Object(p)) => {
            for (k, v) in p {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// A progress bar on standard error (hidden when it is not a terminal).
pub fn progress(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg} {bar:40.cyan/blue} {pos}/{len} [{elapsed_precise} < {eta_precise}] {per_sec}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}
