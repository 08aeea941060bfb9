//! The examples run: `custom_behaviour` through the same functions its `main` calls (a
//! behaviour the crate does not contain, registered, learned with and tested), quickly.

#[path = "../examples/custom_behaviour.rs"]
mod custom_behaviour;

#[test]
fn custom_behaviour_learns_and_tests_with_a_behaviour_of_its_own() {
    let report = custom_behaviour::run(true).unwrap();
    let w = report.behaviours.as_ref().expect("a behaviour section");
    assert_eq!(
        w.set.to_string(),
        "optomotor,avoidance,phonotaxis,wall-following"
    );
    assert_eq!(w.behaviours.len(), 4);
    assert!(w.behaviours.iter().all(|b| b.learned.mean.is_finite()));
    let sum: f64 = w.behaviours.iter().map(|b| b.learned.mean).sum();
    assert!((sum - 1.0).abs() < 1e-4, "{sum}");
    let table = custom_behaviour::table(&report);
    assert!(
        table.contains("wall-following") && table.contains("learned"),
        "{table}"
    );
    assert!(report.per_seed.iter().all(|r| r.learning.actions > 0));
}
