//! The thresholded analysis and the Table 3 renderer on a small hand-made study whose answers
//! are worked out below.
//!
//! Three groups of three agents, all evaluated at 100, 200 and 300 steps:
//!
//! | group | agent curves (failure rate)            | mean curve            |
//! |-------|-----------------------------------------|-----------------------|
//! | 0     | .9 .6 .3 / .8 .5 .4 / .7 .6 .2          | .8   .5667 .3         |
//! | 0.5   | .5 .2 .1 / .6 .3 .1 / .4 .25 .05        | .5   .25   .0833      |
//! | 0.9   | .9 .9 .9 / .95 .9 .85 / 1 .95 .9        | .95  .9167 .8833      |
//!
//! * T = 50 %: group 0.5 reaches it first, at 100 steps (0 only at 300). Best up to 100 steps is
//!   the first evaluation: means .8, .5, .95. Effects −30 and +15 points. 0.5 vs 0: complete
//!   separation of 3 vs 3, R₁ − E = −4.5, z = −4.5/√(9·7/12) = −1.964, p = 0.0495 (◆).
//!   0.9 vs 0: x = .9 .95 1 against .9 .8 .7, mid-ranks give R₁ = 3.5 + 5 + 6 = 14.5,
//!   z = 4/2.291 = 1.746, p = 0.081: not significant.
//! * T = 10 %: only group 0.5 reaches it (.0833 at 300 steps). Best up to 300 = best overall:
//!   means .3, .0833, .8833: effects −21.67 (p = 0.0495, ◆) and +58.33 (complete separation
//!   upwards, p = 0.0495, ◆, detrimental).
//! * T = 1 %: no group reaches it.
//! * best: as T = 10 %.

use feedfreq_stats::{Curve, EffectTable, Group, Outcome, Threshold, thresholded};

fn group(label: &str, rows: [[f64; 3]; 3]) -> Group {
    Group {
        label: label.into(),
        curves: rows
            .iter()
            .map(|r| Curve::new(vec![100.0, 200.0, 300.0], r.to_vec()).unwrap())
            .collect(),
    }
}

fn study() -> Vec<Group> {
    vec![
        group("0", [[0.9, 0.6, 0.3], [0.8, 0.5, 0.4], [0.7, 0.6, 0.2]]),
        group("0.5", [[0.5, 0.2, 0.1], [0.6, 0.3, 0.1], [0.4, 0.25, 0.05]]),
        group(
            "0.9",
            [[0.9, 0.9, 0.9], [0.95, 0.9, 0.85], [1.0, 0.95, 0.9]],
        ),
    ]
}

#[test]
fn thresholds_as_worked_out() {
    let groups = study();
    match thresholded(&groups, 0, Threshold::Rate(0.5)).unwrap() {
        Outcome::Reached {
            reference_steps,
            fastest,
            baseline,
            comparisons,
            ..
        } => {
            assert_eq!(reference_steps, Some(100.0));
            assert_eq!(fastest.as_deref(), Some("0.5"));
            assert!((baseline.mean - 0.8).abs() < 1e-12);
            assert!((comparisons[0].mean_difference + 0.3).abs() < 1e-12);
            assert!((comparisons[0].test.statistic + 1.9639610121239315).abs() < 1e-12);
            assert!((comparisons[0].test.p_value - 0.049534613435626706).abs() < 1e-9);
            assert!((comparisons[1].mean_difference - 0.15).abs() < 1e-12);
            assert!((comparisons[1].test.statistic - 1.7457431218879391).abs() < 1e-12);
            assert!(comparisons[1].test.p_value > 0.05);
        }
        Outcome::NotReached => panic!("50 % is reached"),
    }
    match thresholded(&groups, 0, Threshold::Rate(0.1)).unwrap() {
        Outcome::Reached {
            reference_steps,
            comparisons,
            ..
        } => {
            assert_eq!(reference_steps, Some(300.0));
            assert!((comparisons[0].mean_difference - (0.25 / 3.0 - 0.3)).abs() < 1e-12);
            assert!((comparisons[1].mean_difference - (2.65 / 3.0 - 0.3)).abs() < 1e-12);
        }
        Outcome::NotReached => panic!("10 % is reached"),
    }
    assert_eq!(
        thresholded(&groups, 0, Threshold::Rate(0.01)).unwrap(),
        Outcome::NotReached
    );
    assert!(thresholded(&groups, 5, Threshold::Best).is_err());
}

#[test]
fn table3_renders_the_golden_markdown() {
    let mut table = EffectTable::default();
    table
        .add_condition("toy", &study(), 0, &[0.5, 0.1, 0.01])
        .unwrap();
    let md = table.to_markdown();
    let golden = include_str!("golden/table3_toy.md");
    assert_eq!(md, golden, "rendered:\n{md}");
    let csv = table.to_csv();
    assert!(csv.contains("toy,10,300,0.9,58.33333333333333"), "{csv}");
    assert!(csv.contains("toy,1,,,,,not reached,"));
    let tex = table.to_latex();
    assert!(
        tex.contains("{\\color{red} 58.33\\textsuperscript{\\ding{117}}}"),
        "{tex}"
    );
    assert!(tex.contains("-30.00\\textsuperscript{\\ding{117}}"));
}
