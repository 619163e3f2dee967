//! The docs cannot drift from the program: every `trainer-cli` command in a shell block of the
//! README and the guides parses with the CLI's own parser (its subcommand, flags and values;
//! the `--help` check of each), every script they run exists, and every file a command names
//! under static/, docs/, recipes/ or tests/ is there.

use std::path::Path;

use clap::Parser;
use trainer_cli::cli::Cli;

/// The documents whose commands are checked.
const DOCS: [&str; 4] = [
    "README.md",
    "docs/GUIDE.md",
    "docs/training/README.md",
    "docs/PERFORMANCE.md",
];

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// The commands of a Markdown text's ```sh blocks: continuation lines joined, comments cut,
/// each with the line it starts on.
fn shell_commands(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut in_block = false;
    let mut pending: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim_start();
        if t.starts_with("```") {
            in_block = !in_block && (t == "```sh" || t == "```bash" || t == "```console");
            continue;
        }
        if !in_block {
            continue;
        }
        let code = strip_comment(line);
        let (start, mut acc) = pending.take().unwrap_or((i + 1, String::new()));
        let (body, continued) = match code.trim_end().strip_suffix('\\') {
            Some(b) => (b.to_string(), true),
            None => (code.trim_end().to_string(), false),
        };
        acc.push(' ');
        acc.push_str(body.trim());
        if continued {
            pending = Some((start, acc));
        } else if !acc.trim().is_empty() {
            out.push((start, acc.trim().to_string()));
        }
    }
    out
}

/// A shell line without its comment (a `#` that starts a word, outside quotes).
fn strip_comment(line: &str) -> &str {
    let (mut single, mut double) = (false, false);
    let mut prev = ' ';
    for (i, c) in line.char_indices() {
        match c {
            '\'' if !double => single = !single,
            '"' if !single => double = !double,
            '#' if !single && !double && prev.is_whitespace() => return &line[..i],
            _ => {}
        }
        prev = c;
    }
    line
}

/// The words of one command, up to a pipe, redirection or `&&`, without leading `VAR=value`s.
fn words(command: &str) -> Option<Vec<String>> {
    let all = shlex::split(command)?;
    let stop = |w: &str| matches!(w, "|" | "||" | "&&" | ";" | "<" | ">" | ">>" | "2>" | "&");
    Some(
        all.into_iter()
            .take_while(|w| !stop(w) && !w.starts_with('>'))
            .skip_while(|w| w.contains('=') && !w.starts_with('-'))
            .collect(),
    )
}

#[test]
fn every_documented_command_parses_and_names_files_that_exist() {
    let mut checked = 0;
    let mut problems = Vec::new();
    for doc in DOCS {
        let Ok(text) = std::fs::read_to_string(root().join(doc)) else {
            problems.push(format!("{doc}: missing"));
            continue;
        };
        for (line, command) in shell_commands(&text) {
            let Some(w) = words(&command) else {
                problems.push(format!("{doc}:{line}: unbalanced quotes: {command}"));
                continue;
            };
            let Some(program) = w.first() else { continue };
            let is_cli = program == "trainer-cli"
                || program == "$T"
                || program.ends_with("/trainer-cli")
                || program == "$BIN";
            if is_cli {
                checked += 1;
                let mut argv = vec!["trainer-cli".to_string()];
                argv.extend(w[1..].iter().cloned());
                if let Err(e) = Cli::try_parse_from(&argv) {
                    let first = e.to_string().lines().next().unwrap_or_default().to_string();
                    problems.push(format!("{doc}:{line}: {command}\n    {first}"));
                }
            }
            // Scripts run, and the files the command names, exist.
            for (k, word) in w.iter().enumerate() {
                let word = word.trim_start_matches("./");
                let is_script = k == 0 && word.starts_with("scripts/");
                let names_file = ["static/", "docs/", "recipes/", "tests/data/"]
                    .iter()
                    .any(|p| word.starts_with(p))
                    && !word.contains('*')
                    && !word.contains('$');
                if (is_script || names_file) && !root().join(word).exists() {
                    problems.push(format!("{doc}:{line}: `{word}` does not exist"));
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    assert!(
        checked >= 10,
        "only {checked} trainer-cli commands found in the docs"
    );
}

#[test]
fn the_extractor_joins_continuations_and_cuts_comments_and_pipes() {
    let md = "text\n```sh\n$T eval --policy planner \\\n  --random 5  # five\necho '# not a comment'\n```\n\n```json\n{\"a\": 1}\n```\n";
    let c = shell_commands(md);
    assert_eq!(
        c,
        [
            (3, "$T eval --policy planner --random 5".to_string()),
            (5, "echo '# not a comment'".to_string())
        ]
    );
    assert_eq!(
        words("PARALLEL=3 scripts/x.sh a > out.txt").unwrap(),
        ["scripts/x.sh", "a"]
    );
    assert_eq!(
        words("trainer-cli scenario --random | head").unwrap(),
        ["trainer-cli", "scenario", "--random"]
    );
    let bad = Cli::try_parse_from(["trainer-cli", "eval", "--no-such-flag"]);
    assert!(bad.is_err(), "the parser refuses an unknown flag");
}
