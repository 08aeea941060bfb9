use super::StoppedBy;

#[test]
fn stopped_by_summary_names_every_cause() {
    use StoppedBy::*;
    assert_eq!(StoppedBy::summary(&[Targets]), "the target count");
    assert_eq!(
        StoppedBy::summary(&[Targets, Targets]),
        "the target count in all 2 seeds"
    );
    // A stop by the actions cap is not reported as the a_q criterion.
    assert_eq!(
        StoppedBy::summary(&[Targets, Actions, Targets, AQ]),
        "the target count in 2 of 4 seeds, the learning-action cap in 1, the a_q criterion in 1"
    );
}
