//! Golden digests: fixed seeded episodes must hash to the values in `tests/data/golden.txt`,
//! natively and in wasm32 (run with `cargo test -p skyharvest-tests --target
//! wasm32-unknown-unknown --test golden`). Regenerate after an intended change of behaviour
//! with `UPDATE_GOLDEN=1 cargo test -p skyharvest-tests --test golden`.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test;

const GOLDEN: &str = include_str!("../data/golden.txt");

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test)]
fn golden_episodes_have_their_recorded_digests() {
    let lines = skyharvest_tests::golden_lines();
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/golden.txt");
        std::fs::write(path, lines.join("\n") + "\n").expect("write the golden file");
        return;
    }
    let expected: Vec<&str> = GOLDEN.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(expected.len(), lines.len(), "the golden file lists {} cases, the code {}", expected.len(), lines.len());
    for (got, want) in lines.iter().zip(&expected) {
        assert_eq!(got, want, "digest changed (got left, recorded right)");
    }
}

#[cfg_attr(not(target_arch = "wasm32"), test)]
#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test)]
fn golden_episodes_are_not_trivial() {
    // Guard against a digest of nothing: the cases fly, collect data and meet traffic.
    let cases = skyharvest_tests::golden_cases();
    let mut collected = 0.0;
    let mut collisions = 0;
    for c in &cases {
        let (_, steps, outcome) = skyharvest_tests::run_golden(c);
        assert!(steps > 5, "{} took {steps} steps", c.name);
        collected += outcome.collected;
        collisions += outcome.collided_uav as u32;
    }
    assert!(collected > 10.0);
    assert!(collisions >= 1, "no golden case meets another UAV");
}
