//! Checks shared by the importer targets: a set that imports must keep every promise of a
//! validated `DemoSet`, and must survive a JSON round trip unchanged.

use mkt_gmm::demos::DemoSet;
use mkt_gmm::import::{from_json, to_json};

pub fn check_set(set: &DemoSet) {
    assert!((2..=3).contains(&set.dim()), "dimension {}", set.dim());
    assert!(!set.is_empty());
    for demo in set.demos() {
        assert!(demo.len() >= 2);
        assert_eq!(demo.x.ncols(), set.dim());
        assert!(demo.t.iter().chain(demo.x.iter()).all(|v| v.is_finite()), "non-finite value in an imported demo");
        assert!(demo.t.windows(2).all(|w| w[1] > w[0]), "times not strictly increasing");
        assert!(demo.duration() > 0.0 && demo.duration().is_finite());
    }
    let again = from_json("round-trip.json", to_json(set).as_bytes()).expect("an imported set re-imports from its JSON");
    assert_eq!(again.demos(), set.demos(), "JSON round trip changed the demos");
}
