//! One module per subcommand.

mod distil;
mod ensemble;
mod eval;
mod figure;
mod plot;
mod recipe;
mod recipe_check;
mod scenario;
mod simulate;
mod sweep;
mod sweep_folder;
mod sweep_gather;
mod tables;
mod train;

pub use sweep::Interrupted;

use std::fs;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use uav_core::EnvConfig;
use uav_core::config::Setting;

use crate::cli::{Cli, Command, WorldArgs};
use uav_core::policy::PolicyChoice;

/// Runs the parsed command. Every command but `train` runs on small memory pages
/// ([`crate::pages`]): they need little memory, which huge pages would only zero in bulk;
/// training keeps huge pages for its large buffers.
pub fn run(cli: Cli) -> Result<()> {
    if !matches!(
        cli.command,
        Command::Train(_) | Command::Recipe(_) | Command::Sweep(_)
    ) {
        crate::pages::use_small_pages();
    }
    match cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Scenario(a) => scenario::run(a),
        Command::Train(a) => train::run(*a),
        Command::Plot(a) => plot::run(a),
        Command::Tables(a) => tables::run(a),
        Command::Figure(a) => figure::run(a),
        Command::Ensemble(a) => ensemble::run(a),
        Command::Distil(a) => distil::run(a),
        Command::Recipe(a) => recipe::run(a),
        Command::Sweep(a) => sweep::run(a),
    }
}

/// The interrupt flag of a long command: the first Ctrl-C or SIGTERM raises it (and says
/// `what` happens next: the running training checkpoints at the end of its episode), a second
/// exits at once.
pub fn interrupt_flag(what: &'static str) -> Result<Arc<AtomicBool>> {
    flag_on_signal(what, true)
}

/// Like [`interrupt_flag`], for a process that a scheduler signals (a sweep's task): every
/// signal after the first is ignored, so that a second SIGTERM (Slurm's to the whole job and
/// the array script's, passed on) cannot cut the checkpoint short.
pub fn patient_interrupt_flag(what: &'static str) -> Result<Arc<AtomicBool>> {
    flag_on_signal(what, false)
}

/// A flag the first Ctrl-C or SIGTERM raises; with `second_exits`, a second exits at once,
/// else later ones are ignored.
fn flag_on_signal(what: &'static str, second_exits: bool) -> Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    let raised = stop.clone();
    ctrlc::set_handler(move || {
        let again = raised.swap(true, Ordering::SeqCst);
        match (again, second_exits) {
            (true, true) => {
                eprintln!("\nsecond interrupt: exiting without a checkpoint");
                std::process::exit(130);
            }
            (true, false) => {}
            (false, true) => eprintln!("\ninterrupted: {what} (Ctrl-C again to quit at once)"),
            (false, false) => eprintln!("\ninterrupted: {what}"),
        }
    })
    .context("cannot install the signal handler")?;
    Ok(stop)
}

/// The setting and environment config of a command: `--setting`, else a learned policy's own,
/// else S1; the environment a learned policy was trained in (its observation layout and action
/// set), else the setting's; the other UAVs of `--others-preset`; then `--config` overlaid.
pub fn env_config(args: &WorldArgs, policy: &PolicyChoice) -> Result<(EnvConfig, Setting)> {
    let requested: Option<Setting> = args.setting.map(Into::into);
    let setting = requested
        .or_else(|| policy.setting())
        .unwrap_or(Setting::S1);
    let base = policy.env(requested, &args.others_preset.config());
    Ok((overlay(base, args.config.as_deref())?, setting))
}

/// Overlays the JSON file at `path` (if any) on `base`; omitted fields keep their values.
pub fn overlay<T: serde::Serialize + serde::de::DeserializeOwned>(
    base: T,
    path: Option<&std::path::Path>,
) -> Result<T> {
    let Some(path) = path else { return Ok(base) };
    let text =
        fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    overlay_text(base, &text, &path.display().to_string())
}

/// Overlays the JSON text `text` (from `source`, which refusals name) on `base`; omitted fields
/// keep their values. The refusal names the field (`motion.max_speed: invalid type ...`).
pub fn overlay_text<T: serde::Serialize + serde::de::DeserializeOwned>(
    base: T,
    text: &str,
    source: &str,
) -> Result<T> {
    let most = crate::train::config::MAX_CONFIG_BYTES;
    anyhow::ensure!(
        text.len() <= most,
        "{source}: is {} bytes long, more than the {most} a config may have",
        text.len()
    );
    let mut value: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| anyhow::anyhow!(uav_core::clip::clip(&e.to_string())))
        .with_context(|| format!("{source} is not JSON"))?;
    let mut base = serde_json::to_value(base)?;
    merge(&mut base, value.take());
    serde_path_to_error::deserialize(base)
        .map_err(|e| {
            let path = e.path().to_string();
            anyhow::anyhow!(uav_core::clip::clip(&format!("{path}: {}", e.into_inner())))
        })
        .with_context(|| format!("{source} does not fit the config's fields"))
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
        ProgressStyle::with_template(
            "{msg} {bar:40.cyan/blue} {pos}/{len} [{elapsed_precise} < {eta_precise}] {per_sec}",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}
