//! Hidden-layer activations, as PyTorch 1.10 defines them (`nn.ReLU`, `nn.SELU`, `nn.Softplus`).

use serde::{Deserialize, Serialize};

/// SELU scale λ (Klambauer et al. 2017), PyTorch's constant, to f64 precision.
pub const SELU_LAMBDA: f64 = 1.050_700_987_355_480_5;
/// SELU α, PyTorch's constant, to f64 precision.
pub const SELU_ALPHA: f64 = 1.673_263_242_354_377_2;
const LAMBDA: f32 = SELU_LAMBDA as f32;
const LAMBDA_ALPHA: f32 = (SELU_LAMBDA * SELU_ALPHA) as f32;
/// PyTorch's `Softplus` threshold (β = 1): above it the function is the identity.
pub const SOFTPLUS_THRESHOLD: f32 = 20.0;

/// Activation of every hidden layer of one network; the output layer is linear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    Relu,
    Selu,
    Softplus,
}

impl Activation {
    /// All activations, for parsers and search spaces.
    pub const ALL: [Activation; 3] = [Activation::Relu, Activation::Selu, Activation::Softplus];

    pub fn name(self) -> &'static str {
        match self {
            Activation::Relu => "relu",
            Activation::Selu => "selu",
            Activation::Softplus => "softplus",
        }
    }

    /// Parses `relu`, `selu` or `softplus` (case-insensitive).
    pub fn parse(s: &str) -> Option<Activation> {
        Self::ALL
            .into_iter()
            .find(|a| a.name().eq_ignore_ascii_case(s))
    }

    /// f(z).
    #[inline]
    pub fn apply(self, z: f32) -> f32 {
        match self {
            // Written so that NaN propagates, as in PyTorch (`f32::max` would drop it).
            Activation::Relu => {
                if z <= 0.0 {
                    0.0
                } else {
                    z
                }
            }
            Activation::Selu => {
                if z > 0.0 {
                    LAMBDA * z
                } else {
                    LAMBDA_ALPHA * z.exp_m1()
                }
            }
            // log(1 + e^z) without overflow: identity above the threshold, and ln_1p keeps the
            // tiny values for very negative z.
            Activation::Softplus => {
                if z > SOFTPLUS_THRESHOLD {
                    z
                } else {
                    z.exp().ln_1p()
                }
            }
        }
    }

    /// f'(z), as PyTorch's backward computes it (ReLU: 0 at z = 0; Softplus: 1 above the
    /// threshold, else the logistic function).
    #[inline]
    pub fn derivative(self, z: f32) -> f32 {
        match self {
            Activation::Relu => {
                if z > 0.0 {
                    1.0
                } else {
                    0.0
                }
            }
            Activation::Selu => {
                if z > 0.0 {
                    LAMBDA
                } else {
                    LAMBDA_ALPHA * z.exp()
                }
            }
            Activation::Softplus => {
                if z > SOFTPLUS_THRESHOLD {
                    1.0
                } else {
                    let e = z.exp();
                    e / (e + 1.0)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selu_constants_are_exact() {
        // Klambauer et al. 2017, eq. 14, to the digits PyTorch uses.
        let digits = |s: &str| s.parse::<f64>().unwrap();
        assert_eq!(SELU_LAMBDA, digits("1.0507009873554804934193349852946"));
        assert_eq!(SELU_ALPHA, digits("1.6732632423543772848170429916717"));
        assert_eq!(Activation::Selu.apply(1.0), SELU_LAMBDA as f32);
        let neg = Activation::Selu.apply(-1.0);
        assert!((f64::from(neg) - SELU_LAMBDA * SELU_ALPHA * (-1f64).exp_m1()).abs() < 1e-6);
    }

    #[test]
    fn softplus_is_stable_for_large_magnitudes() {
        let s = Activation::Softplus;
        assert_eq!(s.apply(1e30), 1e30);
        assert_eq!(s.apply(88.0), 88.0);
        assert!(s.apply(-1e30) == 0.0 && s.apply(-1e30).is_finite());
        assert!((s.apply(-20.0) - 2.061_153_6e-9).abs() < 1e-15);
        assert!((s.apply(0.0) - std::f32::consts::LN_2).abs() < 1e-7);
        for z in [-1e30, -100.0, -5.0, 0.0, 5.0, 19.9, 20.1, 100.0, 1e30] {
            let d = s.derivative(z);
            assert!(d.is_finite() && (0.0..=1.0).contains(&d), "{z}: {d}");
        }
    }

    #[test]
    fn nan_propagates_through_every_activation() {
        for a in Activation::ALL {
            assert!(a.apply(f32::NAN).is_nan(), "{a:?}");
        }
        assert_eq!(Activation::Relu.apply(-3.0), 0.0);
    }

    #[test]
    fn names_round_trip() {
        for a in Activation::ALL {
            assert_eq!(Activation::parse(a.name()), Some(a));
        }
        assert_eq!(Activation::parse("ReLU"), Some(Activation::Relu));
        assert_eq!(Activation::parse("tanh"), None);
    }
}
