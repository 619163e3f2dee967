//! The inputs the fuzz harness once failed on (`tests/data/fuzz/PARSER-*.in`), replayed: each
//! is refused or accepted without a panic, within the memory limit, with a short message.

#![cfg(not(target_arch = "wasm32"))]

use skyharvest_tests::fuzz::{self, Failure, NoMemory, Parser};

#[test]
fn every_input_that_once_failed_gets_a_plain_answer() {
    let dir = fuzz::parsers::root().join("tests/data/fuzz");
    let mut replayed = 0;
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/data/fuzz exists")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "in"))
        .collect();
    paths.sort();
    for path in paths {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let parser = Parser::ALL
            .into_iter()
            .filter(|p| name.starts_with(&format!("{}-", p.name())))
            .max_by_key(|p| p.name().len())
            .unwrap_or_else(|| panic!("{name}: no parser of that name"));
        let input = std::fs::read(&path).unwrap();
        let fuzz::Judgement {
            verdict, message, ..
        } = fuzz::judge(parser, &input, &NoMemory);
        // Time is the fuzz run's to judge (a test machine may be slow): only the rest here.
        if let Err(f) = verdict {
            assert!(matches!(f, Failure::Slow(_)), "{name}: {f:?}");
        }
        assert!(
            message <= fuzz::MAX_MESSAGE,
            "{name}: a refusal of {message} characters"
        );
        replayed += 1;
    }
    assert!(replayed >= 4, "{replayed} regression inputs");
}

#[test]
fn the_mutations_of_each_parser_start_from_inputs_it_accepts() {
    for p in Parser::ALL {
        let seeds = p.seed_texts();
        assert!(!seeds.is_empty(), "{}: no seeds", p.name());
        for (k, s) in seeds.iter().enumerate() {
            assert_eq!(p.parse(s.as_bytes()), Ok(()), "{} seed {k}", p.name());
        }
    }
}

#[test]
fn a_short_run_finds_nothing() {
    for p in Parser::ALL {
        let r = fuzz::run(p, 300, 7, 1, &NoMemory);
        assert_eq!(r.inputs, 300);
        let kinds: Vec<_> = r
            .failures
            .iter()
            .filter(|(f, _)| !matches!(f, Failure::Slow(_)))
            .map(|(f, _)| f)
            .collect();
        assert!(kinds.is_empty(), "{}: {kinds:?}", p.name());
        assert!(
            r.refused > 0,
            "{}: the mutations are refused sometimes",
            p.name()
        );
    }
}
