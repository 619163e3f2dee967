//! The Train panel's menu (the app's `RECIPES`) offers exactly the training library's
//! `BrowserRecipe`s, in their order, under their ids and labels: the app's wasm does not link
//! the library, so its list is written out and this test ties the two.
#![cfg(not(target_arch = "wasm32"))]

use skyharvest_trainer::recipes::BrowserRecipe;
use skyharvest_web::training::RECIPES;

#[test]
fn the_panels_menu_is_the_librarys_recipes() {
    let page: Vec<(&str, &str)> = RECIPES.iter().map(|r| (r.id, r.label)).collect();
    let library: Vec<(&str, &str)> = BrowserRecipe::ALL
        .iter()
        .map(|r| (r.id(), r.label()))
        .collect();
    assert_eq!(page, library);
    for r in &RECIPES {
        assert!(!r.about.is_empty(), "{}: no description", r.id);
    }
}
