//! Every shipped hyperparameter file parses and validates; placeholders say so.

use feedfreq_cacla::Hyperparams;
use std::path::Path;

#[test]
fn shipped_files_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/hyperparams");
    let mut checked = 0;
    for sub in [dir.clone(), dir.join("variants")] {
        for entry in std::fs::read_dir(&sub).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let hp = Hyperparams::load(&path).unwrap_or_else(|e| panic!("{e}"));
                let text = std::fs::read_to_string(&path).unwrap();
                assert_eq!(
                    hp.provenance.starts_with("placeholder"),
                    text.starts_with("# PLACEHOLDER"),
                    "{}",
                    path.display()
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 7, "{checked} files");
    let two = Hyperparams::load(&dir.join("variants/nao4-critic-two-layers.toml")).unwrap();
    assert_eq!(two.critic.hidden, [30, 30]);
}
