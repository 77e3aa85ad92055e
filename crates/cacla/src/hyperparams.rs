//! CACLA+Var hyperparameters (the paper's Table 2 names) and their TOML files.

use feedfreq_nn::{Activation, MlpShape};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One network's architecture in a hyperparameter file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkSpec {
    /// Hidden layer widths (1 to 3 layers).
    pub hidden: Vec<usize>,
    /// Activation of every hidden layer.
    pub activation: Activation,
}

impl NetworkSpec {
    /// The network's shape with these input and output sizes.
    pub fn shape(&self, inputs: usize, outputs: usize) -> MlpShape {
        MlpShape::new(inputs, &self.hidden, outputs, self.activation)
    }
}

/// How the critic's squared TD error is differentiated (the key `critic_gradient`).
///
/// The paper does not say. `semi` treats the TD target `y = r + γ V(s')` as a constant (the
/// usual semi-gradient TD(0), Sutton and Barto 2018, §9.3); `residual` differentiates through
/// `V(s')` too (Baird's residual gradient), which is what PyTorch computes when `V(s')` is not
/// detached, as in the public code base descended from the authors' (cacla_var.py; see
/// `docs/FIDELITY.md`, "Fidelity"). [`crate::agent`] gives both gradients.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CriticGradient {
    /// `2 (V(s) − y) ∇V(s)`.
    #[default]
    Semi,
    /// `2 (V(s) − y) (∇V(s) − γ ∇V(s'))`; `∇V(s')` drops out when `s'` is terminal.
    Residual,
}

impl CriticGradient {
    /// Whether this is the default, [`CriticGradient::Semi`].
    pub fn is_semi(&self) -> bool {
        *self == CriticGradient::Semi
    }
}

/// A full CACLA+Var hyperparameter set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hyperparams {
    /// Where the set comes from (free text, carried into results).
    #[serde(default)]
    pub provenance: String,
    /// The actor's Adam learning rate.
    pub actor_learning_rate: f64,
    /// The critic's Adam learning rate.
    pub critic_learning_rate: f64,
    /// σ of the Gaussian exploration noise, in [-1, 1] action units.
    pub exploration_rate: f64,
    /// γ.
    pub discount: f64,
    /// ζ, the rate of CACLA+Var's running TD-error variance (β in van Hasselt and Wiering 2007).
    pub zeta: f64,
    /// var₀, the initial running variance.
    pub initial_variance: f64,
    /// Left out of files (and so of run hashes) while it is the default, so that sets and runs
    /// written before it existed keep their bytes.
    #[serde(default, skip_serializing_if = "CriticGradient::is_semi")]
    pub critic_gradient: CriticGradient,
    /// The actor's architecture.
    pub actor: NetworkSpec,
    /// The critic's architecture.
    pub critic: NetworkSpec,
}

/// A hyperparameter file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct HyperparamsError {
    /// The file (or the name given to [`Hyperparams::from_toml`]).
    pub file: String,
    /// What is wrong: a read or TOML error, or the value out of range.
    pub message: String,
}

impl Hyperparams {
    /// Parses TOML text; `file` names the source in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Hyperparams, HyperparamsError> {
        let err = |message: String| HyperparamsError {
            file: file.to_owned(),
            message,
        };
        let hp: Hyperparams = toml::from_str(text).map_err(|e| err(e.to_string()))?;
        hp.validate().map_err(err)?;
        Ok(hp)
    }

    /// Reads and checks the TOML file at `path`.
    pub fn load(path: &Path) -> Result<Hyperparams, HyperparamsError> {
        let file = path.display().to_string();
        // A regular file of bounded size: `/dev/zero` or a FIFO named as a set is refused.
        let text = feedfreq_kinematics::urdf::screen::read_file(path, "the hyperparameter file")
            .map_err(|message| HyperparamsError {
                file: file.clone(),
                message,
            })?;
        Hyperparams::from_toml(&text, &file)
    }

    /// Checks every value against its allowed range; the message names key, value and range.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("actor_learning_rate", self.actor_learning_rate),
            ("critic_learning_rate", self.critic_learning_rate),
            ("exploration_rate", self.exploration_rate),
            ("initial_variance", self.initial_variance),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{key} = {v}: must be a positive finite number"));
            }
        }
        if !(0.0..=1.0).contains(&self.discount) {
            return Err(format!("discount = {}: allowed is [0, 1]", self.discount));
        }
        if !(self.zeta > 0.0 && self.zeta <= 1.0) {
            return Err(format!("zeta = {}: allowed is (0, 1]", self.zeta));
        }
        for (key, net) in [("actor", &self.actor), ("critic", &self.critic)] {
            net.shape(1, 1)
                .validate()
                .map_err(|e| format!("{key}.hidden = {:?}: {e}", net.hidden))?;
        }
        Ok(())
    }

    /// The set as TOML, as [`Hyperparams::from_toml`] reads it.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("hyperparameters serialise")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAO4: &str = r#"
        provenance = "test"
        actor_learning_rate = 0.00027
        critic_learning_rate = 0.003318
        exploration_rate = 0.401488
        discount = 0.977401
        zeta = 0.027529
        initial_variance = 2.039813
        [actor]
        hidden = [60, 75]
        activation = "relu"
        [critic]
        hidden = [30]
        activation = "softplus"
    "#;

    #[test]
    fn parses_and_round_trips() {
        let hp = Hyperparams::from_toml(NAO4, "nao4.toml").unwrap();
        assert_eq!(hp.actor.hidden, [60, 75]);
        assert_eq!(hp.critic.activation, Activation::Softplus);
        assert_eq!(Hyperparams::from_toml(&hp.to_toml(), "x").unwrap(), hp);
        assert_eq!(hp.critic_gradient, CriticGradient::Semi);
    }

    #[test]
    fn the_critic_gradient_is_written_only_when_it_is_not_the_default() {
        let semi = Hyperparams::from_toml(NAO4, "nao4.toml").unwrap();
        assert!(!semi.to_toml().contains("critic_gradient"));
        let text = format!("critic_gradient = \"residual\"\n{NAO4}");
        let residual = Hyperparams::from_toml(&text, "x").unwrap();
        assert_eq!(residual.critic_gradient, CriticGradient::Residual);
        assert!(
            residual
                .to_toml()
                .contains("critic_gradient = \"residual\"")
        );
        assert_eq!(
            Hyperparams::from_toml(&residual.to_toml(), "x").unwrap(),
            residual
        );
    }

    #[test]
    fn errors_name_the_file_and_the_key() {
        let unknown = NAO4.replace("zeta =", "zetta =");
        let e = Hyperparams::from_toml(&unknown, "h.toml")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("h.toml:") && e.contains("zetta"), "{e}");
        let bad = NAO4.replace("discount = 0.977401", "discount = 1.5");
        let e = Hyperparams::from_toml(&bad, "h.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("discount = 1.5: allowed is [0, 1]"), "{e}");
        let bad = NAO4.replace("hidden = [60, 75]", "hidden = [60, 75, 5, 5]");
        let e = Hyperparams::from_toml(&bad, "h.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("actor.hidden"), "{e}");
        let bad = format!("critic_gradient = \"full\"\n{NAO4}");
        let e = Hyperparams::from_toml(&bad, "h.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("h.toml:") && e.contains("semi") && e.contains("residual"),
            "{e}"
        );
        let bad = NAO4.replace("\"relu\"", "\"tanh\"");
        let e = Hyperparams::from_toml(&bad, "h.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("relu") && e.contains("softplus"), "{e}");
    }
}
