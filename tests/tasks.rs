//! The task family's rules end to end (issue #41): the threshold rule applied to the paper's
//! own conditions (its calibration, stated in `feedfreq_report::heuristic`), from the archive.

use crate::common::{Scratch, reproduce};

/// The rule's levels of the paper's five conditions, from this project's archived table3 L = 0
/// runs: the early level (the second) is 45/50/45/50/50 points where the paper's is 5/25/40/50/50.
#[test]
fn the_threshold_rule_on_the_paper_conditions_gives_the_documented_levels() {
    let scratch = Scratch::new("rule-on-paper");
    let spec = scratch.path().join("rule-on-paper.toml");
    std::fs::write(
        &spec,
        "name = \"rule-on-paper\"\nkind = \"effect-table\"\ndescription = \"the threshold rule on table3's runs\"\n\
         conditions = [\"nao2\", \"nao4\", \"kuka2\", \"kuka4\", \"kuka7\"]\n\
         ask_likelihoods = [0.0, 0.5]\nseeds = 20\nepochs = 100\ndataset_seed = 0\n\
         threshold_rule = \"halfway\"\noutputs = [\"csv\"]\n",
    )
    .unwrap();
    let results = scratch.path().join("results");
    reproduce(&spec, &results, &["--no-train"]);
    let csv =
        std::fs::read_to_string(results.join("rule-on-paper/paper/rule-on-paper.csv")).unwrap();
    let levels = |condition: &str| -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for line in csv
            .lines()
            .filter(|l| l.starts_with(&format!("{condition},")))
        {
            let t = line.split(',').nth(1).unwrap().to_owned();
            if t != "best" && !out.contains(&t) {
                out.push(t);
            }
        }
        out
    };
    let early: Vec<String> = ["nao2", "nao4", "kuka2", "kuka4", "kuka7"]
        .iter()
        .map(|c| levels(c)[1].clone())
        .collect();
    assert_eq!(early, ["45", "50", "45", "50", "50"], "{csv}");
    for c in ["nao2", "nao4", "kuka2", "kuka4", "kuka7"] {
        assert_eq!(levels(c).len(), 5, "{c}: {:?}", levels(c));
    }
    assert_eq!(levels("kuka7"), ["75", "50", "22", "9.7", "4.3"]);
}
