//! Forward kinematics of the two robot arms of the paper (Methods, "Environment").
//!
//! Every chain maps a *full* joint vector (radians, chain order) to the tool point in the
//! chain's base frame, in metres. The chains evaluate exactly what they are given: clipping to
//! joint limits is the environment's job, never done here. Evaluation allocates nothing.
//!
//! Facts (lengths, DH table, frames, tool points) are those of
//! `docs/KINEMATICS.md`: Kofinas et al. 2015 for the NAO H25 V4/V5 arm, classic DH for
//! the KUKA LBR iiwa 14 R820.

use crate::serial_chain::SerialChain;
use glam::{DMat3, DVec3};
use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

/// Largest number of joints of any chain here (the KUKA iiwa has 7; a robot file's chain may
/// have as many).
pub const MAX_JOINTS: usize = 7;

/// Most points [`Chain::points`] writes: the base origin, one per joint and the tool point.
pub const MAX_POINTS: usize = MAX_JOINTS + 2;

/// Which arm of the NAO. The right arm mirrors the left in the torso's x-z plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// The left arm (the paper's).
    Left,
    /// The right arm, mirrored in the torso's x-z plane.
    Right,
}

impl Side {
    /// `+1` for the left arm, `-1` for the right: the sign of every y offset of the chain.
    fn y_sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// Which point of the NAO's forearm is the end effector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NaoTool {
    /// Kofinas' hand effector with WristYaw = 0: ElbowRoll frame + (113.70, 0, -12.31) mm.
    Hand,
    /// The WristYaw joint's origin: ElbowRoll frame + (55.95, 0, 0) mm.
    Wrist,
}

/// NAO H25 V4/V5 arm lengths in metres (Kofinas et al. 2015, Table 1).
pub mod nao_lengths {
    /// Torso origin to the shoulder along y (ShoulderOffsetY).
    pub const SHOULDER_OFFSET_Y: f64 = 0.098;
    /// Torso origin to the shoulder along z (ShoulderOffsetZ).
    pub const SHOULDER_OFFSET_Z: f64 = 0.100;
    /// Shoulder to elbow along y (ElbowOffsetY).
    pub const ELBOW_OFFSET_Y: f64 = 0.015;
    /// Shoulder to elbow along x (UpperArmLength).
    pub const UPPER_ARM_LENGTH: f64 = 0.105;
    /// Elbow to wrist along x (LowerArmLength).
    pub const LOWER_ARM_LENGTH: f64 = 0.05595;
    /// Wrist to hand effector along x (HandOffsetX).
    pub const HAND_OFFSET_X: f64 = 0.05775;
    /// Wrist to hand effector along z, downwards (HandOffsetZ).
    pub const HAND_OFFSET_Z: f64 = 0.01231;
}

/// NAO joint limits in radians, chain order `[ShoulderPitch, ShoulderRoll, ElbowYaw, ElbowRoll]`.
pub fn nao_limits(side: Side) -> [(f64, f64); 4] {
    match side {
        Side::Left => [
            (-2.0857, 2.0857),
            (-0.3142, 1.3265),
            (-2.0857, 2.0857),
            (-1.5446, -0.0349),
        ],
        Side::Right => [
            (-2.0857, 2.0857),
            (-1.3265, 0.3142),
            (-2.0857, 2.0857),
            (0.0349, 1.5446),
        ],
    }
}

/// The NAO arm as Kofinas et al. describe it, in position form (base: Torso frame):
///
/// `p = T(0, ±98, 100) · Ry(ShoulderPitch) · Rz(ShoulderRoll) · T(105, ±15, 0) · Rx(ElbowYaw) · Rz(ElbowRoll) · tool`
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NaoArm {
    /// Which arm.
    pub side: Side,
    /// Which point of the forearm is the end effector.
    pub tool: NaoTool,
}

impl NaoArm {
    /// The arm's joints in chain order, as Aldebaran names them.
    pub const JOINT_NAMES: [&'static str; 4] =
        ["ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll"];

    /// The shoulder joint centre in the torso frame (origin of ShoulderPitch).
    pub fn shoulder(&self) -> DVec3 {
        use nao_lengths::*;
        DVec3::new(
            0.0,
            self.side.y_sign() * SHOULDER_OFFSET_Y,
            SHOULDER_OFFSET_Z,
        )
    }

    fn tool_offset(&self) -> DVec3 {
        use nao_lengths::*;
        match self.tool {
            NaoTool::Hand => DVec3::new(LOWER_ARM_LENGTH + HAND_OFFSET_X, 0.0, -HAND_OFFSET_Z),
            NaoTool::Wrist => DVec3::new(LOWER_ARM_LENGTH, 0.0, 0.0),
        }
    }

    /// Tool point for `q = [ShoulderPitch, ShoulderRoll, ElbowYaw, ElbowRoll]`.
    pub fn position(&self, q: &[f64; 4]) -> DVec3 {
        use nao_lengths::*;
        let elbow = DVec3::new(UPPER_ARM_LENGTH, self.side.y_sign() * ELBOW_OFFSET_Y, 0.0);
        let shoulder_rot = DMat3::from_rotation_y(q[0]) * DMat3::from_rotation_z(q[1]);
        let elbow_rot = DMat3::from_rotation_x(q[2]) * DMat3::from_rotation_z(q[3]);
        self.shoulder() + shoulder_rot * (elbow + elbow_rot * self.tool_offset())
    }
}

/// KUKA LBR iiwa 14 R820, classic Denavit–Hartenberg `Rz(θ) Tz(d) Tx(a) Rx(α)` per joint; joint
/// signs equal KUKA's. Base: robot base, z up along A1. Tool point: centre of the A7 flange.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KukaIiwa14;

impl KukaIiwa14 {
    /// The joints in chain order, as KUKA names them.
    pub const JOINT_NAMES: [&'static str; 7] = ["A1", "A2", "A3", "A4", "A5", "A6", "A7"];
    /// DH `d` in metres.
    pub const D: [f64; 7] = [0.36, 0.0, 0.42, 0.0, 0.40, 0.0, 0.126];
    /// DH `a` in metres (all zero for the iiwa).
    pub const A: [f64; 7] = [0.0; 7];
    /// DH `α` in radians.
    pub const ALPHA: [f64; 7] = [
        -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.0,
    ];
    /// Joint limits in degrees (symmetric, ±).
    pub const LIMITS_DEG: [f64; 7] = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0];

    /// Joint limits in radians, `A1..A7`.
    pub fn limits() -> [(f64, f64); 7] {
        Self::LIMITS_DEG.map(|d| (-d.to_radians(), d.to_radians()))
    }

    /// Flange centre for `q = [A1, …, A7]`.
    ///
    /// The rotations that do not depend on `q` — each joint's `Rx(α)`, and `Rz(0)` of a joint at
    /// +0.0 (the held joints of the 2 and 4 DoF conditions) — are the same matrices as
    /// `DMat3::from_rotation_x(α)` and `DMat3::from_rotation_z(0.0)` build, computed once per
    /// process: the result has the bits of building them on every call, at a fraction of the
    /// sines and cosines.
    pub fn position(&self, q: &[f64; 7]) -> DVec3 {
        let fixed = kuka_rotations();
        let mut rot = DMat3::IDENTITY;
        let mut p = DVec3::ZERO;
        for (i, &theta) in q.iter().enumerate() {
            // Rz(θ) then Tz(d) Tx(a): the translation is (a, 0, d) in the rotated frame.
            rot *= if theta.to_bits() == 0 {
                fixed.z_zero
            } else {
                DMat3::from_rotation_z(theta)
            };
            p += rot * DVec3::new(Self::A[i], 0.0, Self::D[i]);
            rot *= fixed.x_alpha[i];
        }
        p
    }
}

/// The KUKA chain's rotations that do not depend on the joint angles.
struct KukaRotations {
    /// `DMat3::from_rotation_x(KukaIiwa14::ALPHA[i])`.
    x_alpha: [DMat3; 7],
    /// `DMat3::from_rotation_z(0.0)`.
    z_zero: DMat3,
}

fn kuka_rotations() -> &'static KukaRotations {
    static ROTATIONS: std::sync::OnceLock<KukaRotations> = std::sync::OnceLock::new();
    ROTATIONS.get_or_init(|| KukaRotations {
        x_alpha: KukaIiwa14::ALPHA.map(DMat3::from_rotation_x),
        z_zero: DMat3::from_rotation_z(0.0),
    })
}

/// A kinematic chain that a condition can drive.
#[derive(Clone, Debug, PartialEq)]
pub enum Chain {
    /// The real NAO arm.
    Nao(NaoArm),
    /// The NAO 4 DoF model of a public code base descended from the authors' (see
    /// `docs/KINEMATICS.md`): the real chain with ShoulderRoll and ElbowRoll shifted by
    /// +π/2 and ElbowYaw negated, positions relative to the shoulder, while keeping the real joint
    /// limits; its reachable set is therefore not the real NAO's. Offered so that the difference
    /// can be measured.
    NaoShifted(NaoArm),
    /// The KUKA LBR iiwa 14 R820.
    Kuka(KukaIiwa14),
    /// A chain compiled from a robot description (URDF; [`crate::robot`]).
    Serial(Arc<SerialChain>),
}

impl Chain {
    /// Number of joints of the full chain.
    pub fn joints(&self) -> usize {
        match self {
            Chain::Nao(_) | Chain::NaoShifted(_) => 4,
            Chain::Kuka(_) => 7,
            Chain::Serial(c) => c.dof(),
        }
    }

    /// Names of the full chain's joints, in order.
    pub fn joint_names(&self) -> Vec<&str> {
        match self {
            Chain::Nao(_) | Chain::NaoShifted(_) => NaoArm::JOINT_NAMES.to_vec(),
            Chain::Kuka(_) => KukaIiwa14::JOINT_NAMES.to_vec(),
            Chain::Serial(c) => c.joint_names().iter().map(String::as_str).collect(),
        }
    }

    /// Joint limits of the full chain (radians); only the first [`Chain::joints`] entries are used.
    pub fn limits(&self) -> [(f64, f64); MAX_JOINTS] {
        let mut out = [(0.0, 0.0); MAX_JOINTS];
        match self {
            Chain::Nao(arm) | Chain::NaoShifted(arm) => {
                out[..4].copy_from_slice(&nao_limits(arm.side))
            }
            Chain::Kuka(_) => out = KukaIiwa14::limits(),
            Chain::Serial(c) => out[..c.dof()].copy_from_slice(c.limits()),
        }
        out
    }

    /// The chain as a polyline for drawing (metres, base frame), for the full joint vector `q`:
    /// the base frame's origin, the joints' origins in chain order (the NAO: shoulder, elbow,
    /// wrist), then the tool point, which is [`Chain::position`]. Returns how many points it
    /// wrote to the front of `out`; consecutive points may coincide (KUKA joints whose offsets
    /// are zero). Allocates nothing.
    ///
    /// # Panics
    /// If `q.len()` differs from [`Chain::joints`], as [`Chain::position`].
    pub fn points(&self, q: &[f64], out: &mut [DVec3; MAX_POINTS]) -> usize {
        let tool = self.position(q);
        let mut n = 0;
        let mut push = |p: DVec3| {
            out[n] = p;
            n += 1;
        };
        match self {
            Chain::Nao(arm) | Chain::NaoShifted(arm) => {
                use nao_lengths::*;
                let (origin, q) = match self {
                    Chain::NaoShifted(_) => (
                        arm.shoulder(),
                        [q[0], q[1] + FRAC_PI_2, -q[2], q[3] + FRAC_PI_2],
                    ),
                    _ => (DVec3::ZERO, [q[0], q[1], q[2], q[3]]),
                };
                let elbow = DVec3::new(UPPER_ARM_LENGTH, arm.side.y_sign() * ELBOW_OFFSET_Y, 0.0);
                let shoulder_rot = DMat3::from_rotation_y(q[0]) * DMat3::from_rotation_z(q[1]);
                let elbow_rot = DMat3::from_rotation_x(q[2]) * DMat3::from_rotation_z(q[3]);
                if origin == DVec3::ZERO {
                    push(DVec3::ZERO);
                }
                push(arm.shoulder() - origin);
                push(arm.shoulder() + shoulder_rot * elbow - origin);
                if arm.tool == NaoTool::Hand {
                    let wrist = DVec3::new(LOWER_ARM_LENGTH, 0.0, 0.0);
                    push(arm.shoulder() + shoulder_rot * (elbow + elbow_rot * wrist) - origin);
                }
            }
            Chain::Kuka(_) => {
                let mut rot = DMat3::IDENTITY;
                let mut p = DVec3::ZERO;
                push(p);
                for (i, &theta) in q.iter().enumerate().take(6) {
                    rot *= DMat3::from_rotation_z(theta);
                    p += rot * DVec3::new(KukaIiwa14::A[i], 0.0, KukaIiwa14::D[i]);
                    rot *= kuka_rotations().x_alpha[i];
                    push(p);
                }
            }
            Chain::Serial(c) => {
                push(DVec3::ZERO);
                let mut rot = DMat3::IDENTITY;
                let mut p = DVec3::ZERO;
                for (seg, &x) in c.segments().iter().zip(q) {
                    p += rot * seg.translation;
                    push(p);
                    rot *= seg.rotation;
                    match seg.motion {
                        crate::serial_chain::Motion::Revolute => {
                            let (s, c) = x.sin_cos();
                            let (cx, cy) = (rot.x_axis, rot.y_axis);
                            rot.x_axis = cx * c + cy * s;
                            rot.y_axis = cy * c - cx * s;
                        }
                        crate::serial_chain::Motion::Prismatic => p += rot.z_axis * x,
                    }
                }
            }
        }
        push(tool);
        n
    }

    /// Tool point (metres, base frame) for the full joint vector `q` (length [`Chain::joints`]).
    ///
    /// # Panics
    /// If `q.len()` differs from [`Chain::joints`]; callers (conditions) guarantee it.
    pub fn position(&self, q: &[f64]) -> DVec3 {
        assert_eq!(q.len(), self.joints(), "joint vector length");
        match self {
            Chain::Nao(arm) => arm.position(&[q[0], q[1], q[2], q[3]]),
            Chain::NaoShifted(arm) => {
                let shifted = [q[0], q[1] + FRAC_PI_2, -q[2], q[3] + FRAC_PI_2];
                arm.position(&shifted) - arm.shoulder()
            }
            Chain::Kuka(k) => {
                let mut full = [0.0; 7];
                full.copy_from_slice(q);
                k.position(&full)
            }
            Chain::Serial(c) => c.position(q),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn nao_left_zero_pose_hand_matches_reference_check() {
        let arm = NaoArm {
            side: Side::Left,
            tool: NaoTool::Hand,
        };
        let p = arm.position(&[0.0; 4]);
        assert!((p - DVec3::new(0.2187, 0.113, 0.08769)).length() < 1e-12);
    }

    #[test]
    fn kuka_cached_rotations_change_no_bit() {
        // The chain as it was computed before the fixed rotations were cached.
        fn direct(q: &[f64; 7]) -> DVec3 {
            let mut rot = DMat3::IDENTITY;
            let mut p = DVec3::ZERO;
            for (i, &theta) in q.iter().enumerate() {
                rot *= DMat3::from_rotation_z(theta);
                p += rot * DVec3::new(KukaIiwa14::A[i], 0.0, KukaIiwa14::D[i]);
                rot *= DMat3::from_rotation_x(KukaIiwa14::ALPHA[i]);
            }
            p
        }
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for k in 0..20_000 {
            let mut q = [0.0; 7];
            for (i, x) in q.iter_mut().enumerate() {
                let r = next();
                *x = match (k + i) % 5 {
                    0 => 0.0,
                    1 => -0.0,
                    _ => ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 6.0,
                };
            }
            let (a, b) = (KukaIiwa14.position(&q), direct(&q));
            assert_eq!(
                a.to_array().map(f64::to_bits),
                b.to_array().map(f64::to_bits),
                "{q:?}"
            );
        }
    }

    #[test]
    fn kuka_reference_poses_from_the_facts_sheet() {
        let up = KukaIiwa14.position(&[0.0; 7]);
        assert!((up - DVec3::new(0.0, 0.0, 1.306)).length() < 1e-12);
        let mut q = [0.0; 7];
        q[1] = FRAC_PI_2;
        let p = KukaIiwa14.position(&q);
        assert!((p - DVec3::new(0.946, 0.0, 0.36)).length() < 1e-12, "{p}");
    }

    #[test]
    fn chains_do_not_clip_to_limits() {
        let chain = Chain::Kuka(KukaIiwa14);
        let mut q = [0.0; 7];
        q[1] = 3.0; // beyond the ±120° limit of A2
        let mut clipped = q;
        clipped[1] = 120f64.to_radians();
        assert!((chain.position(&q) - chain.position(&clipped)).length() > 0.1);
    }

    proptest! {
        /// `p_R(q1, -q2, -q3, -q4) = diag(1, -1, 1) p_L(q1, q2, q3, q4)` for both tool points.
        #[test]
        fn nao_mirror_identity(q in proptest::array::uniform4(-3.0f64..3.0), wrist in any::<bool>()) {
            let tool = if wrist { NaoTool::Wrist } else { NaoTool::Hand };
            let left = NaoArm { side: Side::Left, tool }.position(&q);
            let right = NaoArm { side: Side::Right, tool }.position(&[q[0], -q[1], -q[2], -q[3]]);
            prop_assert!((right - DVec3::new(left.x, -left.y, left.z)).length() < 1e-12);
        }

        /// No chain can reach farther from its shoulder than the sum of its link lengths.
        #[test]
        fn kuka_reach_is_bounded(q in proptest::array::uniform7(-3.0f64..3.0)) {
            let p = KukaIiwa14.position(&q);
            prop_assert!((p - DVec3::new(0.0, 0.0, 0.36)).length() <= 0.946 + 1e-12);
        }
    }
}
