//! The parsers fuzzed, each as the front end reaches it (the text read from a file must be
//! UTF-8 first), with the valid inputs its mutations start from.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use base64::Engine as _;
use rand::{Rng, RngExt};
use serde_json::Value;
use uav_core::policy::PolicyChoice;
use uav_core::qnet::{Dense, LayerFile, PolicyFile};
use uav_core::scenario::Scenario;

use super::mutate::{mutate, mutate_bytes};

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
    /// A training config (`config.json` of `train --resume`).
    TrainConfig,
}

impl Parser {
    /// Every parser.
    pub const ALL: [Parser; 6] = [
        Parser::Scenario,
        Parser::Batch,
        Parser::Policy,
        Parser::Share,
        Parser::Recipe,
        Parser::TrainConfig,
    ];

    /// Its name (`scripts/fuzz.sh`'s argument, the regression files' prefix).
    pub fn name(self) -> &'static str {
        match self {
            Parser::Scenario => "scenario",
            Parser::Batch => "batch",
            Parser::Policy => "policy",
            Parser::Share => "share",
            Parser::Recipe => "recipe",
            Parser::TrainConfig => "train-config",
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
            Parser::TrainConfig => trainer_cli::train::TrainConfig::from_json(text)
                .and_then(|cfg| cfg.validate())
                .map_err(|e| format!("{e:#}")),
        }
    }

    /// The valid inputs its mutations start from.
    pub fn seeds(self) -> Vec<String> {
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

    /// One mutated input from `seed` (its JSON tree when it has one).
    pub fn mutate(self, rng: &mut impl Rng, seed: &str, tree: Option<&Value>) -> Vec<u8> {
        match self {
            Parser::Batch => {
                // Each line of the batch mutated as a scenario, or the whole text's bytes.
                if rng.random_bool(0.3) {
                    return mutate_bytes(rng, seed.as_bytes());
                }
                let mut out = Vec::new();
                for line in seed.lines() {
                    let t: Option<Value> = serde_json::from_str(line).ok();
                    let m = if rng.random_bool(0.5) {
                        mutate(rng, line, t.as_ref())
                    } else {
                        line.as_bytes().to_vec()
                    };
                    out.extend(m);
                    out.push(b'\n');
                }
                out
            }
            Parser::Share => {
                let (head, data) = seed.split_once("s=").unwrap_or(("#", seed));
                match rng.random_range(0..10u32) {
                    0..=5 => {
                        // A mutated scenario, well encoded.
                        let json = base64::engine::general_purpose::URL_SAFE_NO_PAD
                            .decode(data)
                            .unwrap_or_default();
                        let text = String::from_utf8_lossy(&json).into_owned();
                        let tree: Option<Value> = serde_json::from_str(&text).ok();
                        let m = mutate(rng, &text, tree.as_ref());
                        let enc = base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(m);
                        format!("{head}s={enc}").into_bytes()
                    }
                    6 if rng.random_ratio(1, 50) => {
                        // A 10 MB link.
                        format!("{head}s={}", "A".repeat(10 << 20)).into_bytes()
                    }
                    _ => mutate_bytes(rng, seed.as_bytes()),
                }
            }
            Parser::Recipe => {
                if rng.random_bool(0.5) {
                    mutate_lines(rng, seed).into_bytes()
                } else {
                    mutate_bytes(rng, seed.as_bytes())
                }
            }
            _ => mutate(rng, seed, tree),
        }
    }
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

/// The shipped example scenarios.
fn scenarios() -> Vec<String> {
    files(&root().join("static/scenarios"), "json")
        .into_iter()
        .filter(|t| Scenario::from_json(t).is_ok())
        .collect()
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
