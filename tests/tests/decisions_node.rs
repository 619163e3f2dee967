//! The decision benchmark in wasm32 under Node: times 1000 decisions of the shipped
//! d3qn-s1 at J = 20 (after a warm-up pass; observation and forward pass also apart) and
//! prints µs per decision; the actions must be the ones recorded natively. Run in release:
//! `cargo test -p skyharvest-tests --target wasm32-unknown-unknown --release --test
//! decisions_node`.
#![cfg(target_arch = "wasm32")]

mod wasm_decisions;

use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test]
fn decisions_are_timed_and_match_native() {
    wasm_decisions::run("node");
}
