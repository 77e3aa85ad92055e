//! Every shipped hyperparameter file parses and validates; placeholders say so.

use feedfreq_cacla::{CriticGradient, Hyperparams, NetworkSpec};
use std::path::Path;

#[test]
fn shipped_files_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/hyperparams");
    let mut checked = 0;
    let subdirs = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir());
    for sub in std::iter::once(dir.clone()).chain(subdirs) {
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

/// The descendant reading of a known set changes exactly two things: the critic's one width
/// becomes two layers of it, and the critic learns by the residual gradient.
#[test]
fn descendant_sets_are_the_known_sets_read_the_descendants_way() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/hyperparams");
    for condition in ["nao4", "kuka7"] {
        let known = Hyperparams::load(&dir.join(format!("{condition}.toml"))).unwrap();
        let read = Hyperparams::load(&dir.join(format!("descendant/{condition}.toml"))).unwrap();
        let [width] = known.critic.hidden[..] else {
            panic!("{condition}: the known critic has one width");
        };
        let want = Hyperparams {
            provenance: read.provenance.clone(),
            critic_gradient: CriticGradient::Residual,
            critic: NetworkSpec {
                hidden: vec![width, width],
                ..known.critic.clone()
            },
            ..known
        };
        assert_eq!(read, want, "{condition}");
    }
}

/// A carried-variance variant changes one thing: the running TD variance starts small, where a
/// trained agent's ends, instead of at the searched initial value.
#[test]
fn carried_variance_variants_change_only_the_initial_variance() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/hyperparams");
    for condition in ["nao2", "kuka2"] {
        let base = Hyperparams::load(&dir.join(format!("{condition}.toml"))).unwrap();
        let variant =
            Hyperparams::load(&dir.join(format!("variants/{condition}-carried-variance.toml")))
                .unwrap();
        assert!(
            variant.initial_variance < base.initial_variance / 10.0,
            "{condition}: {} against {}",
            variant.initial_variance,
            base.initial_variance
        );
        let want = Hyperparams {
            provenance: variant.provenance.clone(),
            initial_variance: variant.initial_variance,
            ..base
        };
        assert_eq!(variant, want, "{condition}");
    }
}
