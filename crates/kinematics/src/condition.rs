//! The experimental conditions of the paper (Methods, "Environment", and Table 1).
//!
//! A [`Condition`] is plain data: a chain, which of its joints move, the task space the tool point
//! moves in, the goal zone radius and the episode bounds. A variant (the other arm, the NAO's
//! wrist point, another goal radius) is a builder call or a name suffix, e.g. `nao4-right-wrist`.

use crate::chain::{Chain, KukaIiwa14, MAX_JOINTS, MAX_POINTS, NaoArm, NaoTool, Side};
use crate::task_space::TaskSpace;
use glam::DVec3;
use std::f64::consts::PI;

/// Maximum joint displacement per step, π/10 rad (Methods, "State and Action Spaces").
pub const MAX_DISPLACEMENT: f64 = PI / 10.0;

/// The names [`Condition::by_name`] accepts before any `-left|-right|-hand|-wrist` suffix.
pub const BASE_NAMES: [&str; 6] = ["nao2", "nao4", "kuka2", "kuka4", "kuka7", "nao4-alt"];

/// The paper's five conditions, in its order.
pub const PAPER_NAMES: [&str; 5] = ["nao2", "nao4", "kuka2", "kuka4", "kuka7"];

/// The paper condition that a condition name models: every name is a variant of the paper
/// condition it starts with (`nao4-alt`, `nao4-wrist` and `nao4-right` model `nao4`). `None` for
/// a name that starts with none of them.
pub fn paper_condition(name: &str) -> Option<&'static str> {
    PAPER_NAMES.iter().copied().find(|b| name.starts_with(b))
}

/// Error for a condition name that is not known.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown condition `{name}`: allowed are {allowed}{tasks} (NAO names may end in -left|-right and -hand|-wrist)",
    allowed = BASE_NAMES.join(", "),
    tasks = if registered.is_empty() { String::new() } else { format!(" and the robot files' tasks {}", registered.join(", ")) }
)]
pub struct UnknownCondition {
    /// The name as given.
    pub name: String,
    /// The tasks of the registered robot files when the name was looked up
    /// ([`crate::robot::register_dir`]).
    pub registered: Vec<String>,
}

/// One reaching task: a chain with some joints moving and the others held at zero.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    name: String,
    chain: Chain,
    /// Indices into the full chain of the joints that move, in chain order.
    active: Vec<usize>,
    /// Values of the joints that do not move (zero for the paper's conditions; a robot file's
    /// `hold`); only the first [`Chain::joints`] entries are used.
    rest: [f64; MAX_JOINTS],
    /// Limits of the moving joints (radians), same order as `active`.
    limits: Vec<(f64, f64)>,
    task: TaskSpace,
    goal_radius: f64,
    max_displacement: f64,
    steps_max: usize,
    n_train: usize,
}

impl Condition {
    fn new(
        name: &str,
        chain: Chain,
        active: &[usize],
        task: TaskSpace,
        goal_radius: f64,
        steps_max: usize,
        n_train: usize,
    ) -> Self {
        let full = chain.limits();
        Condition {
            name: name.to_owned(),
            chain,
            active: active.to_vec(),
            rest: [0.0; MAX_JOINTS],
            limits: active.iter().map(|&j| full[j]).collect(),
            task,
            goal_radius,
            max_displacement: MAX_DISPLACEMENT,
            steps_max,
            n_train,
        }
    }

    /// A condition on any chain (a robot file's task: [`crate::robot`]): `active` indexes the
    /// moving joints in chain order, `rest` holds the others.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn from_parts(
        name: &str,
        chain: Chain,
        active: &[usize],
        rest: [f64; MAX_JOINTS],
        task: TaskSpace,
        goal_radius: f64,
        steps_max: usize,
        n_train: usize,
    ) -> Self {
        let mut c = Self::new(name, chain, active, task, goal_radius, steps_max, n_train);
        c.rest = rest;
        c
    }

    fn nao(name: &str, active: &[usize], task: TaskSpace, steps_max: usize, n: usize) -> Self {
        let arm = NaoArm {
            side: Side::Left,
            tool: NaoTool::Hand,
        };
        Self::new(name, Chain::Nao(arm), active, task, 0.0175, steps_max, n)
    }

    fn kuka(name: &str, active: &[usize], task: TaskSpace, n: usize) -> Self {
        Self::new(name, Chain::Kuka(KukaIiwa14), active, task, 0.150, 60, n)
    }

    /// NAO 2 DoF: ShoulderRoll and ElbowRoll of the left arm; the hand moves in the plane
    /// z = 87.69 mm, so the task space is (x, y). GZR 17.5 mm, Steps_max 20, N_train 220.
    pub fn nao2() -> Self {
        Self::nao("nao2", &[1, 3], TaskSpace::Plane([0, 1]), 20, 220)
    }

    /// NAO 4 DoF: all four arm joints of the left arm, 3-D task space, the *wrist* point as the
    /// end effector. Steps_max 40, N_train 2200. The wrist point (the end of the four-joint
    /// chain, the point the code base descended from the authors' tracks) rather than Kofinas'
    /// hand point: its reachable volume gives Table 1's G_min as 269 against the paper's 224
    /// (the hand point: 833), and at paper scale it agrees with 40 of the paper's 60 NAO 4 DoF
    /// cells, none opposite, against the hand point's 34 and 1 (docs/FIDELITY.md,
    /// "Fidelity"). `nao4-hand` is the hand point.
    pub fn nao4() -> Self {
        Self::nao("nao4", &[0, 1, 2, 3], TaskSpace::Space, 40, 2200).with_tool(NaoTool::Wrist)
    }

    /// NAO 4 DoF as modelled by the public code base descended from the authors' (see
    /// [`Chain::NaoShifted`]): right arm, wrist point, positions relative to the shoulder.
    pub fn nao4_alt() -> Self {
        let arm = NaoArm {
            side: Side::Right,
            tool: NaoTool::Wrist,
        };
        let mut c = Self::nao4();
        c.name = "nao4-alt".into();
        c.chain = Chain::NaoShifted(arm);
        c.limits = c.active.iter().map(|&j| c.chain.limits()[j]).collect();
        c
    }

    /// KUKA 2 DoF: A2 and A4, the others at zero; the flange moves in the x-z plane.
    /// GZR 150 mm, Steps_max 60, N_train 380.
    pub fn kuka2() -> Self {
        Self::kuka("kuka2", &[1, 3], TaskSpace::Plane([0, 2]), 380)
    }

    /// KUKA 4 DoF: A1–A4, the others at zero. N_train 2600.
    pub fn kuka4() -> Self {
        Self::kuka("kuka4", &[0, 1, 2, 3], TaskSpace::Space, 2600)
    }

    /// KUKA 7 DoF: all seven joints. N_train 2600.
    pub fn kuka7() -> Self {
        Self::kuka("kuka7", &[0, 1, 2, 3, 4, 5, 6], TaskSpace::Space, 2600)
    }

    /// The five conditions of the paper, in the paper's order.
    pub fn paper() -> [Condition; 5] {
        [
            Self::nao2(),
            Self::nao4(),
            Self::kuka2(),
            Self::kuka4(),
            Self::kuka7(),
        ]
    }

    /// Looks a condition up by name: one of [`BASE_NAMES`], for NAO optionally followed by
    /// `-left`/`-right` and `-hand`/`-wrist` (e.g. `nao2-right-wrist`).
    ///
    /// Any other name is looked up among the tasks of the registered robot files
    /// ([`crate::robot`]).
    pub fn by_name(name: &str) -> Result<Self, UnknownCondition> {
        let unknown = || UnknownCondition {
            name: name.to_owned(),
            registered: crate::robot::registered_names(),
        };
        if !BASE_NAMES.iter().any(|b| name.starts_with(b)) {
            return crate::robot::lookup(name).ok_or_else(unknown);
        }
        let (base, rest) = BASE_NAMES
            .iter()
            .filter(|b| name.starts_with(*b))
            .max_by_key(|b| b.len())
            .map(|b| (*b, &name[b.len()..]))
            .ok_or_else(unknown)?;
        let mut cond = match base {
            "nao2" => Self::nao2(),
            "nao4" => Self::nao4(),
            "nao4-alt" => Self::nao4_alt(),
            "kuka2" => Self::kuka2(),
            "kuka4" => Self::kuka4(),
            "kuka7" => Self::kuka7(),
            _ => return Err(unknown()),
        };
        let is_nao = matches!(cond.chain, Chain::Nao(_) | Chain::NaoShifted(_));
        for suffix in rest.split('-').filter(|s| !s.is_empty()) {
            cond = match (suffix, is_nao) {
                ("left", true) => cond.with_side(Side::Left),
                ("right", true) => cond.with_side(Side::Right),
                ("hand", true) => cond.with_tool(NaoTool::Hand),
                ("wrist", true) => cond.with_tool(NaoTool::Wrist),
                _ => return Err(unknown()),
            };
        }
        if !rest.is_empty() && !rest.starts_with('-') {
            return Err(unknown());
        }
        cond.name = name.to_owned();
        Ok(cond)
    }

    /// The same condition on the other NAO arm (no effect on the KUKA). The moving joints'
    /// limits follow the arm.
    pub fn with_side(mut self, side: Side) -> Self {
        if let Chain::Nao(arm) | Chain::NaoShifted(arm) = &mut self.chain {
            arm.side = side;
        }
        let full = self.chain.limits();
        self.limits = self.active.iter().map(|&j| full[j]).collect();
        self
    }

    /// The same condition with another NAO tool point (no effect on the KUKA).
    pub fn with_tool(mut self, tool: NaoTool) -> Self {
        if let Chain::Nao(arm) | Chain::NaoShifted(arm) = &mut self.chain {
            arm.tool = tool;
        }
        self
    }

    /// The same condition with another goal zone radius (metres).
    pub fn with_goal_radius(mut self, radius: f64) -> Self {
        self.goal_radius = radius;
        self
    }

    /// The same condition with other episode bounds.
    pub fn with_episode_bounds(mut self, steps_max: usize, n_train: usize) -> Self {
        self.steps_max = steps_max;
        self.n_train = n_train;
        self
    }

    /// The name the condition was looked up by (as [`Condition::by_name`] was given it), or
    /// its constructor's name (`kuka7`). [`Display`](std::fmt::Display) writes it too.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Everything about the task that can change a training run, without the name: the chain
    /// (arm, tool point), the moving joints and their limits, the task space, the goal zone,
    /// the displacement bound, Steps_max and N_train (floats in their exact round-trip form).
    /// Two names for one task (`nao4-wrist`, `nao4-left-wrist`) have one identity; renaming
    /// what a name means (say, `nao4`'s tool point) changes it.
    pub fn identity(&self) -> String {
        let identity = format!(
            "{:?}|active={:?}|limits={:?}|task={:?}|goal_radius={:?}|max_displacement={:?}|steps_max={}|n_train={}",
            self.chain,
            self.active,
            self.limits,
            self.task,
            self.goal_radius,
            self.max_displacement,
            self.steps_max,
            self.n_train
        );
        // Held joints away from zero exist only in robot files' tasks; the paper's conditions keep
        // the identity (and so the run hashes) they had before holding was possible.
        if self.rest.iter().any(|&x| x != 0.0) {
            format!("{identity}|rest={:?}", &self.rest[..self.chain.joints()])
        } else {
            identity
        }
    }

    /// The kinematic chain, all of its joints (the moving ones are [`Condition::active_joints`]).
    pub fn chain(&self) -> &Chain {
        &self.chain
    }
    /// Number of moving joints (the DoF of the condition).
    pub fn dof(&self) -> usize {
        self.active.len()
    }
    /// Indices of the moving joints in the full chain.
    pub fn active_joints(&self) -> &[usize] {
        &self.active
    }
    /// Names of the moving joints, in order.
    pub fn active_joint_names(&self) -> Vec<&str> {
        let names = self.chain.joint_names();
        self.active.iter().map(|&j| names[j]).collect()
    }
    /// Limits (radians) of the moving joints, in order.
    pub fn limits(&self) -> &[(f64, f64)] {
        &self.limits
    }
    /// The coordinates the goals are given in (a plane of the base frame, or all of it).
    pub fn task_space(&self) -> TaskSpace {
        self.task
    }
    /// Dimension of the task space: 2 for the 2 DoF conditions, 3 otherwise.
    pub fn task_dim(&self) -> usize {
        self.task.dim()
    }
    /// Goal zone radius (GZR) in metres.
    pub fn goal_radius(&self) -> f64 {
        self.goal_radius
    }
    /// Maximum joint displacement per step (radians).
    pub fn max_displacement(&self) -> f64 {
        self.max_displacement
    }
    /// Episode length limit Steps_max used by the experiments.
    pub fn steps_max(&self) -> usize {
        self.steps_max
    }
    /// Training (and test) set size N_train used by the experiments.
    pub fn n_train(&self) -> usize {
        self.n_train
    }

    /// Clips the moving joints `q` to their limits, in place.
    pub fn clamp_to_limits(&self, q: &mut [f64]) {
        for (x, &(lo, hi)) in q.iter_mut().zip(&self.limits) {
            *x = x.clamp(lo, hi);
        }
    }

    /// Whether every moving joint of `q` lies within its limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.iter()
            .zip(&self.limits)
            .all(|(&x, &(lo, hi))| (lo..=hi).contains(&x))
    }

    /// Tool point in the chain's base frame (metres) for the moving joints `q`; the other
    /// joints are at their held values (zero for the paper's conditions). No clipping, no
    /// allocation.
    pub fn tool_point(&self, q: &[f64]) -> DVec3 {
        debug_assert_eq!(q.len(), self.active.len());
        let mut full = self.rest;
        for (&j, &x) in self.active.iter().zip(q) {
            full[j] = x;
        }
        self.chain.position(&full[..self.chain.joints()])
    }

    /// The chain as a polyline (base origin, joints, tool point; see [`Chain::points`]) for the
    /// moving joints `q`, the others at their held values; returns the number of points.
    pub fn chain_points(&self, q: &[f64], out: &mut [DVec3; MAX_POINTS]) -> usize {
        debug_assert_eq!(q.len(), self.active.len());
        let mut full = self.rest;
        for (&j, &x) in self.active.iter().zip(q) {
            full[j] = x;
        }
        self.chain.points(&full[..self.chain.joints()], out)
    }

    /// Tool point in task-space coordinates (length [`Condition::task_dim`]) written to `out`.
    pub fn task_point(&self, q: &[f64], out: &mut [f64]) {
        self.task.project(self.tool_point(q), out);
    }
}

/// `"kuka7".parse::<Condition>()` is [`Condition::by_name`], with its error.
impl std::str::FromStr for Condition {
    type Err = UnknownCondition;

    fn from_str(name: &str) -> Result<Self, UnknownCondition> {
        Condition::by_name(name)
    }
}

/// The condition's name ([`Condition::name`]). A name [`Condition::by_name`] resolved parses back
/// to the same condition; the builder calls (`with_goal_radius`, …) keep the name, not the task.
impl std::fmt::Display for Condition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name)
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn every_name_models_the_paper_condition_it_starts_with() {
        for name in PAPER_NAMES {
            assert_eq!(paper_condition(name), Some(name));
        }
        assert_eq!(paper_condition("nao4-alt"), Some("nao4"));
        // One task under two names has one identity; another tool point has another.
        let id = |n: &str| Condition::by_name(n).unwrap().identity();
        assert_eq!(id("nao4-wrist"), id("nao4-left-wrist"));
        assert_eq!(
            id("nao4"),
            id("nao4-left-wrist"),
            "nao4 is the left arm's wrist point"
        );
        assert_ne!(id("nao4"), id("nao4-hand"));
        assert_ne!(id("nao4-wrist"), id("nao4-alt"));
        assert!(!id("kuka7").contains("kuka7"), "the name is not part of it");
        assert_eq!(paper_condition("nao4-right-wrist"), Some("nao4"));
        assert_eq!(paper_condition("nao2-hand"), Some("nao2"));
        assert_eq!(paper_condition("cartpole"), None);
    }

    use super::*;

    /// The drawn chain is the chain: it ends at the tool point, bit for bit, and its links are
    /// rigid (each segment's length is the same in every configuration).
    #[test]
    fn chain_points_end_at_the_tool_point_along_rigid_links() {
        for name in BASE_NAMES
            .iter()
            .copied()
            .chain(["nao4-hand", "nao2-right-wrist"])
        {
            let cond = Condition::by_name(name).unwrap();
            let mut lengths: Option<Vec<f64>> = None;
            for k in 0..25 {
                let q: Vec<f64> = cond
                    .limits()
                    .iter()
                    .enumerate()
                    .map(|(i, &(lo, hi))| lo + (hi - lo) * ((k * 7 + i * 3) % 11) as f64 / 10.0)
                    .collect();
                let mut out = [DVec3::ZERO; MAX_POINTS];
                let n = cond.chain_points(&q, &mut out);
                assert!(n >= 3, "{name}: {n} points");
                assert_eq!(out[n - 1], cond.tool_point(&q), "{name}");
                let l: Vec<f64> = out[..n].windows(2).map(|w| w[0].distance(w[1])).collect();
                match &lengths {
                    None => lengths = Some(l),
                    Some(first) => {
                        for (a, b) in first.iter().zip(&l) {
                            assert!((a - b).abs() < 1e-12, "{name}: {first:?} vs {l:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn names_resolve_and_unknown_names_list_the_allowed_ones() {
        for name in BASE_NAMES {
            assert_eq!(Condition::by_name(name).unwrap().name(), name);
        }
        let c = Condition::by_name("nao2-right-wrist").unwrap();
        assert_eq!(
            c.chain(),
            &Chain::Nao(NaoArm {
                side: Side::Right,
                tool: NaoTool::Wrist
            })
        );
        assert_eq!(c.limits(), &[(-1.3265, 0.3142), (0.0349, 1.5446)]);
        for bad in ["nao3", "kuka7-right", "nao2x", "nao2-up", ""] {
            let err = Condition::by_name(bad).unwrap_err().to_string();
            assert!(err.contains("kuka7") && err.contains(bad), "{err}");
        }
    }

    #[test]
    fn names_parse_as_by_name_looks_them_up_and_display_writes_them_back() {
        let kuka: Condition = "kuka7".parse().unwrap();
        assert_eq!(kuka, Condition::kuka7());
        for name in ["nao2", "nao4-alt", "nao2-right-wrist", "nao4-hand", "kuka4"] {
            let c: Condition = name.parse().unwrap();
            assert_eq!(c, Condition::by_name(name).unwrap());
            assert_eq!(c.to_string(), name);
            assert_eq!(c.to_string().parse::<Condition>().unwrap(), c);
        }
        for bad in ["kuka9", "kuka7-right", "nao2x", ""] {
            let err = bad.parse::<Condition>().unwrap_err();
            assert_eq!(err, Condition::by_name(bad).unwrap_err());
            assert_eq!(err.name, bad);
        }
    }

    #[test]
    fn conditions_move_the_joints_the_paper_names() {
        assert_eq!(
            Condition::nao2().active_joint_names(),
            ["ShoulderRoll", "ElbowRoll"]
        );
        assert_eq!(Condition::kuka2().active_joint_names(), ["A2", "A4"]);
        assert_eq!(
            Condition::kuka4().active_joint_names(),
            ["A1", "A2", "A3", "A4"]
        );
        assert_eq!(Condition::kuka7().dof(), 7);
        assert_eq!(Condition::nao4().dof(), 4);
        for c in Condition::paper() {
            assert_eq!(c.task_dim(), if c.dof() == 2 { 2 } else { 3 });
            assert_eq!(c.max_displacement(), PI / 10.0);
        }
    }

    #[test]
    fn two_dof_conditions_stay_in_their_plane() {
        let nao = Condition::nao2();
        let kuka = Condition::kuka2();
        for q in [[0.3, -0.5], [1.2, -1.5], [-0.3, -0.04]] {
            assert!((nao.tool_point(&q).z - 0.08769).abs() < 1e-12);
            assert!(kuka.tool_point(&[q[0] * 2.0, q[1]]).y.abs() < 1e-12);
        }
    }

    #[test]
    fn clamping_respects_limits() {
        let c = Condition::kuka2();
        let mut q = [5.0, -5.0];
        assert!(!c.within_limits(&q));
        c.clamp_to_limits(&mut q);
        assert!(c.within_limits(&q));
        let lim = 120f64.to_radians();
        assert_eq!(q, [lim, -lim]);
    }
}
