//! The CSV importer on arbitrary bytes: an error or a valid set, never a panic.
#![no_main]

#[path = "../common/mod.rs"]
mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(set) = mkt_gmm::import::from_csv("fuzz.csv", data) {
        common::check_set(&set);
    }
    // The format detection in front of it must not panic either, whatever the name says.
    if let Ok(set) = mkt_gmm::import::import_bytes("fuzz", data) {
        common::check_set(&set);
    }
});
