//! The Train panel's menu (the app's `RECIPES`) offers exactly the training library's
//! `BrowserRecipe`s, in their order, under their ids and labels, and the paper's three settings
//! under the library's ids: the app's wasm does not link
//! the library, so its list is written out and this test ties the two.
#![cfg(not(target_arch = "wasm32"))]

use skyharvest_trainer::recipes::{BrowserRecipe, parse_setting, setting_id};
use skyharvest_web::training::{RECIPES, SETTINGS};
use uav_core::config::Setting;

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

#[test]
fn the_panels_settings_are_the_papers_three() {
    let ids: Vec<&str> = SETTINGS.iter().map(|(id, _)| *id).collect();
    assert_eq!(ids, Setting::ALL.map(setting_id));
    for (id, label) in SETTINGS {
        let s = parse_setting(id).unwrap();
        // The label names the setting's deadline.
        assert!(
            label.contains(&format!("T_t = {} s", s.deadline_s())),
            "{label}"
        );
    }
}
