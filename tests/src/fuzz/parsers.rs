//! The parsers fuzzed, each as the front end reaches it (the text read from a file must be
//! UTF-8 first), with the valid inputs its mutations start from.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use base64::Engine as _;
use rand::{Rng, RngExt};
use serde_json::Value;
use uav_core::EnvConfig;
use uav_core::config::Setting;
use uav_core::observation::Observer;
use uav_core::policy::PolicyChoice;
use uav_core::qnet::Algo;
use uav_core::qnet::{Dense, LayerFile, PolicyFile};
use uav_core::scenario::Scenario;
use uav_core::world::World;

use super::mutate::{mutate, mutate_bytes};

/// A valid input, prepared once for its mutations: its text, its JSON tree when it has one, and
/// the parts a parser mutates one by one (a batch's lines; a share link's scenario, decoded),
/// each with its tree.
#[derive(Clone, Debug)]
pub struct Seed {
    /// The input as the parser reads it.
    pub text: String,
    /// Its JSON tree, if it is JSON.
    pub tree: Option<Value>,
    /// Its parts, each with its JSON tree.
    pub parts: Vec<(String, Option<Value>)>,
}

impl Seed {
    fn new(parser: Parser, text: String) -> Seed {
        let tree = |t: &str| serde_json::from_str::<Value>(t).ok();
        let parts: Vec<String> = match parser {
            Parser::Batch => text.lines().map(str::to_string).collect(),
            Parser::Share => {
                let data = text.split_once("s=").map_or(text.as_str(), |(_, d)| d);
                let json = base64::engine::general_purpose::URL_SAFE_NO_PAD
                    .decode(data)
                    .unwrap_or_default();
                vec![String::from_utf8_lossy(&json).into_owned()]
            }
            _ => Vec::new(),
        };
        Seed {
            tree: tree(&text),
            parts: parts
                .into_iter()
                .map(|p| {
                    let t = tree(&p);
                    (p, t)
                })
                .collect(),
            text,
        }
    }
}

/// A parser of user input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Parser {
    /// A scenario file (`Scenario::from_json`, the CLI's `--scenario`, the app's import).
    Scenario,
    /// A JSON-lines batch of scenarios (`--batch`).
    Batch,
    /// A policy file (`PolicyFile::from_json` and the policy built from it: `--weights`, the
    /// app's import).
    Policy,
    /// A share link's fragment (`#s=...`, the app).
    Share,
    /// A recipe file (`trainer-cli recipe`).
    Recipe,
    /// A sweep file (`trainer-cli sweep`), its tasks expanded and their stages parsed.
    Sweep,
    /// A training config (`config.json` of `train --resume`).
    TrainConfig,
    /// An environment config overlay (`--config FILE` of eval, simulate, train), overlaid on
    /// the defaults, then a world built with it, observed and stepped three times.
    EnvConfig,
    /// A training config overlay (`train --train-config FILE`), overlaid on the defaults and
    /// checked as `train` checks it before its first episode.
    TrainOverlay,
    /// The app's policy menu (`policies/index.json`).
    PolicyIndex,
}

impl Parser {
    /// Every parser.
    pub const ALL: [Parser; 10] = [
        Parser::Scenario,
        Parser::Batch,
        Parser::Policy,
        Parser::Share,
        Parser::Recipe,
        Parser::Sweep,
        Parser::TrainConfig,
        Parser::EnvConfig,
        Parser::TrainOverlay,
        Parser::PolicyIndex,
    ];

    /// Its name (`scripts/fuzz.sh`'s argument, the regression files' prefix).
    pub fn name(self) -> &'static str {
        match self {
            Parser::Scenario => "scenario",
            Parser::Batch => "batch",
            Parser::Policy => "policy",
            Parser::Share => "share",
            Parser::Recipe => "recipe",
            Parser::Sweep => "sweep",
            Parser::TrainConfig => "train-config",
            Parser::EnvConfig => "env-config",
            Parser::TrainOverlay => "train-overlay",
            Parser::PolicyIndex => "policy-index",
        }
    }

    /// The parser of that name.
    pub fn from_name(name: &str) -> Option<Parser> {
        Parser::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Parses `input`: `Ok` when accepted, the refusal's message otherwise.
    pub fn parse(self, input: &[u8]) -> Result<(), String> {
        let text = std::str::from_utf8(input).map_err(|e| format!("not UTF-8 text: {e}"))?;
        match self {
            Parser::Scenario => Scenario::from_json(text)
                .map(drop)
                .map_err(|e| e.to_string()),
            Parser::Batch => trainer_cli::io::parse_batch(text, "batch")
                .map(drop)
                .map_err(|e| format!("{e:#}")),
            Parser::Policy => {
                let file = PolicyFile::from_json(text).map_err(|e| e.to_string())?;
                PolicyChoice::learned("fuzz", Arc::new(file))
                    .map(drop)
                    .map_err(|e| e.to_string())
            }
            Parser::Share => skyharvest_web::share::decode(text).map(drop),
            Parser::Recipe => trainer_cli::recipe::Recipe::parse(text)
                .map(drop)
                .map_err(|e| format!("{e:#}")),
            Parser::Sweep => trainer_cli::sweep::Sweep::parse(text)
                .map(drop)
                .map_err(|e| format!("{e:#}")),
            Parser::TrainConfig => trainer_cli::train::TrainConfig::from_json(text)
                .and_then(|cfg| cfg.validate())
                .map_err(|e| format!("{e:#}")),
            Parser::EnvConfig => fly_env(text),
            Parser::TrainOverlay => {
                trainer_cli::commands::overlay_text(train_base(), text, "train-config")
                    .and_then(|cfg| cfg.validate())
                    .map_err(|e| format!("{e:#}"))
            }
            Parser::PolicyIndex => skyharvest_web::policies::parse_manifest(text).map(drop),
        }
    }

    /// The valid inputs its mutations start from, prepared.
    pub fn seeds(self) -> Vec<Seed> {
        self.seed_texts()
            .into_iter()
            .map(|t| Seed::new(self, t))
            .collect()
    }

    /// The valid inputs its mutations start from.
    pub fn seed_texts(self) -> Vec<String> {
        match self {
            Parser::Scenario => scenarios(),
            Parser::Batch => {
                let s = scenarios()
                    .iter()
                    .map(|t| {
                        Scenario::from_json(t)
                            .expect("a shipped scenario")
                            .to_json_line()
                    })
                    .collect::<Vec<_>>();
                s.chunks(3).map(|c| c.join("\n")).collect()
            }
            Parser::Policy => vec![small_policy()],
            Parser::Share => scenarios()
                .iter()
                .map(|t| {
                    let s = Scenario::from_json(t).expect("a shipped scenario");
                    format!("#{}", skyharvest_web::share::encode(&s))
                })
                .collect(),
            Parser::Recipe => files(&root().join("recipes"), "toml"),
            // The project's sweeps (a recipe task's file named from the root, wherever this
            // runs) and the tests' one.
            Parser::Sweep => {
                let recipes = format!("\"{}/recipes/", root().display());
                let mut out: Vec<String> = files(&root().join("sweeps"), "toml")
                    .into_iter()
                    .map(|t| t.replace("\"recipes/", &recipes))
                    .collect();
                out.extend(std::fs::read_to_string(root().join("tests/data/sweep-tiny.toml")).ok());
                out
            }
            Parser::EnvConfig => {
                let full = serde_json::to_string_pretty(&EnvConfig::default())
                    .expect("the default config serialises");
                let mut out = vec![full];
                // The env parts of the training overlays: what a person writes by hand.
                for t in files(&root().join("docs/training"), "json") {
                    if let Some(env) = serde_json::from_str::<Value>(&t)
                        .ok()
                        .and_then(|v| v.get("env").cloned())
                    {
                        out.push(env.to_string());
                    }
                }
                out.sort();
                out.dedup();
                out
            }
            Parser::TrainOverlay => files(&root().join("docs/training"), "json"),
            Parser::PolicyIndex => vec![
                std::fs::read_to_string(root().join("static/policies/index.json"))
                    .expect("the shipped policy index"),
            ],
            Parser::TrainConfig => {
                let mut out = Vec::new();
                for name in ["d3qn-s1-long", "d3qn-s1-guarded-dqfd-decay-long"] {
                    let p = root().join("docs/training").join(name).join("config.json");
                    if let Ok(t) = std::fs::read_to_string(&p) {
                        out.push(t);
                    }
                }
                out
            }
        }
    }

    /// One mutated input from `seed`.
    pub fn mutate(self, rng: &mut impl Rng, seed: &Seed) -> Vec<u8> {
        match self {
            Parser::Batch => {
                // Each line of the batch mutated as a scenario, or the whole text's bytes.
                if rng.random_bool(0.3) {
                    return mutate_bytes(rng, seed.text.as_bytes());
                }
                let mut out = Vec::new();
                for (line, tree) in &seed.parts {
                    let m = if rng.random_bool(0.5) {
                        mutate(rng, line, tree.as_ref())
                    } else {
                        line.as_bytes().to_vec()
                    };
                    out.extend(m);
                    out.push(b'\n');
                }
                out
            }
            Parser::Share => {
                let head = seed.text.split_once("s=").map_or("#", |(h, _)| h);
                let (text, tree) = &seed.parts[0];
                super::mutate::share_link(rng, head, text, tree.as_ref(), seed.text.as_bytes())
            }
            Parser::Recipe | Parser::Sweep => {
                if rng.random_bool(0.5) {
                    mutate_lines(rng, &seed.text).into_bytes()
                } else {
                    mutate_bytes(rng, seed.text.as_bytes())
                }
            }
            _ => mutate(rng, &seed.text, seed.tree.as_ref()),
        }
    }
}

/// The training config an overlay is laid on (`train`'s defaults for D3QN in S1).
fn train_base() -> trainer_cli::train::TrainConfig {
    trainer_cli::train::TrainConfig::new("fuzz", Algo::D3qn, Setting::S1)
}

/// `text` overlaid on the default environment config, then a world of a shipped scenario built
/// with it, observed and stepped three times (what `eval --config` does first).
fn fly_env(text: &str) -> Result<(), String> {
    thread_local! {
        static SCENARIO: Scenario = Scenario::from_json(
            &std::fs::read_to_string(root().join("static/scenarios/fig6-n10.json"))
                .expect("a shipped scenario"),
        )
        .expect("a shipped scenario parses");
    }
    let cfg = trainer_cli::commands::overlay_text(EnvConfig::default(), text, "config")
        .map_err(|e| format!("{e:#}"))?;
    let mut world = SCENARIO
        .with(|s| World::new(&cfg, s))
        .map_err(|e| e.to_string())?;
    let mut obs = Vec::new();
    let mut observer = Observer::new();
    for _ in 0..3 {
        observer.observe(&world, &mut obs);
        if world.is_done() {
            break;
        }
        world.step(0);
    }
    Ok(())
}

/// Line mutations of a TOML text: a line dropped, repeated, or a value replaced.
fn mutate_lines(rng: &mut impl Rng, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        return String::new();
    }
    for _ in 0..rng.random_range(1..=3u32) {
        let i = rng.random_range(0..lines.len());
        match rng.random_range(0..4u32) {
            0 => {
                lines.remove(i);
            }
            1 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            2 => {
                if let Some((k, _)) = lines[i].split_once('=') {
                    let v = ["-1", "nan", "inf", "\"\"", "[]", "1e999", "\"x\"", "0"]
                        [rng.random_range(0..8)];
                    lines[i] = format!("{k}= {v}");
                }
            }
            _ => lines[i] = lines[i].replace("--", "---"),
        }
        if lines.is_empty() {
            break;
        }
    }
    lines.join("\n")
}

/// The repository's root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn files(dir: &Path, ext: &str) -> Vec<String> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    paths.retain(|p| p.extension().is_some_and(|e| e == ext));
    paths.sort();
    paths
        .iter()
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .collect()
}

/// The shipped example scenarios, and a team's (three UAVs, `uavs`).
fn scenarios() -> Vec<String> {
    let team = uav_core::config::GeneratorConfig {
        team: uav_core::config::Range::new(3, 3),
        ..Default::default()
    };
    let mut out: Vec<String> = files(&root().join("static/scenarios"), "json")
        .into_iter()
        .filter(|t| Scenario::from_json(t).is_ok())
        .collect();
    out.push(
        uav_core::scenario::generate(&team, &mut uav_core::rng::stream(3, 0))
            .expect("a team's scenario")
            .to_json_pretty(),
    );
    out
}

/// A valid policy file with the shipped default's settings but a network of 4 hidden units, so
/// that a million of its mutations parse in seconds.
fn small_policy() -> String {
    let p = root().join("static/policies/d3qn-s1-distilled.json");
    let text = std::fs::read_to_string(&p).expect("the shipped default policy");
    let mut file = PolicyFile::from_json(&text).expect("the shipped default policy parses");
    let inputs = file.layers[0].inputs;
    let outputs = file.layers.last().expect("layers").outputs;
    let dense = |inputs: usize, outputs: usize| Dense {
        inputs,
        outputs,
        weights: (0..inputs * outputs)
            .map(|k| (k % 7) as f32 * 0.01)
            .collect(),
        bias: vec![0.0; outputs],
    };
    file.layers = vec![
        LayerFile::from_dense(&dense(inputs, 4)),
        LayerFile::from_dense(&dense(4, outputs)),
    ];
    file.meta.clear();
    let out = file.to_json();
    PolicyFile::from_json(&out).expect("the small policy parses");
    out
}
