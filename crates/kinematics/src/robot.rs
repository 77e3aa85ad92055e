//! Robot files: reaching tasks on any serial arm described in URDF, without writing Rust.
//!
//! A robot file (`experiments/robots/<robot>.toml`) names a URDF file beside it, the chain's base
//! and tip links, an optional tool offset, and one or more tasks:
//!
//! ```toml
//! urdf = "panda/panda.urdf"      # relative to this file
//! base = "panda_link0"           # optional: the URDF's root link
//! tip = "panda_link8"
//! tool = [0.0, 0.0, 0.1034]      # optional: metres, in the tip link's frame
//!
//! [[tasks]]
//! name = "panda4"
//! joints = ["panda_joint1", "panda_joint2", "panda_joint4", "panda_joint6"]  # the moving joints
//! hold = { panda_joint4 = -1.5708 }  # values of the joints that do not move (default 0)
//! goal_radius = 0.15             # metres
//! task_space = "space"           # or a plane: "xy", "xz", "yz" (the tip must stay in it)
//! steps_max = 60                 # optional: derived by Table 1's rules when absent
//! n_train = 2600                 # optional: derived likewise
//! ```
//!
//! A task is a [`Condition`] like the paper's: once its file is registered ([`register_dir`],
//! [`register_file`]), [`Condition::by_name`] finds it, so every command and spec that takes a
//! condition takes it. Registering compiles the chain once ([`crate::urdf`]); evaluation
//! allocates nothing. Moving joints are revolute or continuous (the action bound π/10 is an
//! angle); prismatic and fixed joints may sit anywhere on the chain, held.
//!
//! Episode bounds absent from the file follow [`crate::boundary`]'s rules, measured with
//! [`MeasureSettings::for_table`] the first time the task is looked up in a process (seconds for
//! a 3-D task) and then kept.

use crate::boundary::{self, MeasureSettings};
use crate::chain::{Chain, MAX_JOINTS};
use crate::condition::{BASE_NAMES, Condition};
use crate::serial_chain::{Motion, SerialChain};
use crate::task_space::TaskSpace;
use crate::urdf::{Description, RobotError, screen};
use glam::DVec3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock, RwLock};

/// The file's layout (unknown keys are errors, so that a misspelt key is not silently ignored).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    urdf: PathBuf,
    #[serde(default)]
    base: Option<String>,
    tip: String,
    #[serde(default)]
    tool: Option<[f64; 3]>,
    #[serde(default)]
    tasks: Vec<TaskEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TaskEntry {
    name: String,
    joints: Vec<String>,
    #[serde(default)]
    hold: BTreeMap<String, f64>,
    goal_radius: f64,
    #[serde(default)]
    task_space: Option<String>,
    #[serde(default)]
    steps_max: Option<usize>,
    #[serde(default)]
    n_train: Option<usize>,
}

/// Largest Steps_max and N_train a robot file may give (far above the paper's 60 and 2600).
pub const MAX_STEPS_MAX: usize = 10_000;
/// See [`MAX_STEPS_MAX`].
pub const MAX_N_TRAIN: usize = 1_000_000;

/// One task of a robot file, compiled.
#[derive(Debug, Clone)]
pub struct Task {
    name: String,
    source: String,
    robot: String,
    chain: Arc<SerialChain>,
    active: Vec<usize>,
    rest: [f64; MAX_JOINTS],
    task_space: TaskSpace,
    goal_radius: f64,
    steps_max: Option<usize>,
    n_train: Option<usize>,
}

impl Task {
    /// The condition name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The robot file it comes from.
    pub fn source(&self) -> &str {
        &self.source
    }
    /// The URDF's robot name.
    pub fn robot(&self) -> &str {
        &self.robot
    }
    /// Number of moving joints.
    pub fn dof(&self) -> usize {
        self.active.len()
    }
    /// Goal zone radius, metres.
    pub fn goal_radius(&self) -> f64 {
        self.goal_radius
    }

    /// Steps_max and N_train as the file gives them (`None` where it leaves them to Table 1's
    /// rules).
    pub fn stated_bounds(&self) -> (Option<usize>, Option<usize>) {
        (self.steps_max, self.n_train)
    }

    /// Steps_max and N_train by Table 1's rules ([`boundary::derive`] with
    /// [`MeasureSettings::for_table`]), whatever the file states: this measures the reachable
    /// set, seconds for a 3-D task. N_train is at least 1.
    pub fn derived_bounds(&self) -> (usize, usize) {
        let cond = self.condition_with(1, 1);
        let d = boundary::derive(&cond, MeasureSettings::for_table(&cond));
        (d.steps_max as usize, (d.n_train as usize).max(1))
    }

    fn condition_with(&self, steps_max: usize, n_train: usize) -> Condition {
        Condition::from_parts(
            &self.name,
            Chain::Serial(self.chain.clone()),
            &self.active,
            self.rest,
            self.task_space,
            self.goal_radius,
            steps_max,
            n_train,
        )
    }

    /// The condition, with episode bounds from the file or, where it has none, derived.
    fn condition(&self) -> Condition {
        match (self.steps_max, self.n_train) {
            (Some(steps_max), Some(n_train)) => self.condition_with(steps_max, n_train),
            (steps_max, n_train) => {
                let derived = self.derived_bounds();
                self.condition_with(steps_max.unwrap_or(derived.0), n_train.unwrap_or(derived.1))
            }
        }
    }
}

struct Entry {
    task: Task,
    condition: OnceLock<Condition>,
}

fn registry() -> &'static RwLock<Vec<Arc<Entry>>> {
    static REGISTRY: OnceLock<RwLock<Vec<Arc<Entry>>>> = OnceLock::new();
    REGISTRY.get_or_init(|| RwLock::new(Vec::new()))
}

/// Reads every `*.toml` robot file in `dir` (sorted by name; a missing folder has none) and
/// registers its tasks. Returns the task names, in order.
pub fn register_dir(dir: &Path) -> Result<Vec<String>, RobotError> {
    let shown = dir.display().to_string();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| RobotError::new(&shown, format!("cannot list: {e}")))?;
        let path = entry.path();
        // A symlinked robot file is read like any other (its target must be a regular file,
        // which reading it checks); folders and other entries are not robot files.
        let is_dir = std::fs::metadata(&path).is_ok_and(|m| m.is_dir());
        if !is_dir && path.extension().is_some_and(|e| e == "toml") {
            files.push(path);
        }
    }
    files.sort();
    let mut names = Vec::new();
    for file in files {
        names.extend(register_file(&file)?);
    }
    Ok(names)
}

/// Reads one robot file (its URDF relative to it) and registers its tasks.
pub fn register_file(path: &Path) -> Result<Vec<String>, RobotError> {
    let shown = path.display().to_string();
    let text = screen::read_file(path, "the robot file").map_err(|e| RobotError::new(&shown, e))?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    register_text(&text, &shown, |urdf| {
        let full = dir.join(urdf);
        screen::read_file(&full, &full.display().to_string())
            .map_err(|e| RobotError::new(&shown, format!("urdf = \"{}\": {e}", urdf.display())))
    })
}

/// Checks a robot file given as text as [`register_text`] would, without registering it: the
/// names of the tasks it defines, or the error. For validating a file, and for the tests that
/// feed generated files in.
pub fn check_text(
    text: &str,
    origin: &str,
    urdf: impl Fn(&Path) -> Result<String, RobotError>,
) -> Result<Vec<String>, RobotError> {
    Ok(compile(text, origin, urdf)?
        .into_iter()
        .map(|t| t.name)
        .collect())
}

/// Registers the tasks of a robot file given as text; `origin` names it in errors and in
/// [`Task::source`], and `urdf` returns the text of the URDF file the robot file names (for a
/// package that embeds its robot files). Registering the same task again is a no-op; another
/// definition under a registered name is an error.
pub fn register_text(
    text: &str,
    origin: &str,
    urdf: impl Fn(&Path) -> Result<String, RobotError>,
) -> Result<Vec<String>, RobotError> {
    let tasks = compile(text, origin, urdf)?;
    let mut reg = registry().write().unwrap_or_else(|e| e.into_inner());
    for task in &tasks {
        if let Some(old) = reg.iter().find(|e| e.task.name == task.name) {
            let same = old.task.chain == task.chain
                && old.task.active == task.active
                && old.task.rest == task.rest
                && old.task.task_space == task.task_space
                && old.task.goal_radius == task.goal_radius
                && old.task.steps_max == task.steps_max
                && old.task.n_train == task.n_train;
            if !same {
                return Err(RobotError::new(
                    origin,
                    format!(
                        "task `{}` is already defined, differently, by {}",
                        task.name, old.task.source
                    ),
                ));
            }
        }
    }
    let mut names = Vec::new();
    for task in tasks {
        names.push(task.name.clone());
        if !reg.iter().any(|e| e.task.name == task.name) {
            reg.push(Arc::new(Entry {
                task,
                condition: OnceLock::new(),
            }));
        }
    }
    Ok(names)
}

/// Every registered task, in registration order.
pub fn registered() -> Vec<Task> {
    let reg = registry().read().unwrap_or_else(|e| e.into_inner());
    reg.iter().map(|e| e.task.clone()).collect()
}

/// The registered task's condition, if `name` is one.
pub(crate) fn lookup(name: &str) -> Option<Condition> {
    let entry = {
        let reg = registry().read().unwrap_or_else(|e| e.into_inner());
        reg.iter().find(|e| e.task.name == name)?.clone()
    };
    Some(
        entry
            .condition
            .get_or_init(|| entry.task.condition())
            .clone(),
    )
}

/// Names of the registered tasks.
pub(crate) fn registered_names() -> Vec<String> {
    let reg = registry().read().unwrap_or_else(|e| e.into_inner());
    reg.iter().map(|e| e.task.name.clone()).collect()
}

fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 64
        && name.starts_with(|c: char| c.is_ascii_alphabetic())
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

fn compile(
    text: &str,
    origin: &str,
    urdf: impl Fn(&Path) -> Result<String, RobotError>,
) -> Result<Vec<Task>, RobotError> {
    let err = |m: String| RobotError::new(origin, m);
    let file: RobotFile = toml::from_str(text).map_err(|e| {
        err(format!(
            "not a robot file: {e} (keys: urdf, base, tip, tool, [[tasks]] with name, joints, \
             hold, goal_radius, task_space, steps_max, n_train)"
        ))
    })?;
    let urdf_name = format!("{origin} (urdf = \"{}\")", file.urdf.display());
    let description = Description::parse(&urdf(&file.urdf)?, &urdf_name)?;
    let tool = DVec3::from_array(file.tool.unwrap_or([0.0; 3]));
    if !(tool.is_finite() && tool.abs().max_element() <= screen::MAX_COORDINATE) {
        return Err(err(format!(
            "tool = {:?}: allowed are three finite metres of magnitude at most {}",
            file.tool,
            screen::MAX_COORDINATE
        )));
    }
    let chain = Arc::new(description.chain(file.base.as_deref(), &file.tip, tool)?);
    if chain.dof() > MAX_JOINTS {
        return Err(err(format!(
            "the chain from `{}` to `{}` has {} movable joints; at most {MAX_JOINTS} are supported",
            chain.base(),
            chain.tip_link(),
            chain.dof()
        )));
    }
    if file.tasks.is_empty() {
        return Err(err(
            "no [[tasks]]: a robot file defines at least one task".into()
        ));
    }
    let movable = chain.joint_names().join(", ");
    let mut tasks: Vec<Task> = Vec::new();
    for (t, entry) in file.tasks.iter().enumerate() {
        let at = |m: String| err(format!("tasks[{t}] (`{}`): {m}", entry.name));
        if !valid_name(&entry.name) {
            return Err(at(
                "name must start with a letter and hold only letters, digits, `-` and `_` \
                 (at most 64)"
                    .into(),
            ));
        }
        if let Some(b) = BASE_NAMES.iter().find(|b| entry.name.starts_with(**b)) {
            return Err(at(format!(
                "a task name may not start with the built-in condition name `{b}` (the built-in \
                 names are {})",
                BASE_NAMES.join(", ")
            )));
        }
        if tasks.iter().any(|o| o.name == entry.name) {
            return Err(at("the file defines this name twice".into()));
        }
        let index = |joint: &str, key: &str| {
            chain
                .joint_names()
                .iter()
                .position(|n| n == joint)
                .ok_or_else(|| {
                    at(format!(
                        "{key} names `{joint}`, which is not a movable joint of the chain from \
                         `{}` to `{}`; those are {movable}",
                        chain.base(),
                        chain.tip_link()
                    ))
                })
        };
        if entry.joints.is_empty() {
            return Err(at(format!(
                "joints is empty; name the moving joints among {movable}"
            )));
        }
        let mut active = Vec::new();
        for joint in &entry.joints {
            let j = index(joint, "joints")?;
            if active.contains(&j) {
                return Err(at(format!("joints names `{joint}` twice")));
            }
            if chain.segments()[j].motion == Motion::Prismatic {
                return Err(at(format!(
                    "`{joint}` is prismatic: moving joints must be revolute or continuous (the \
                     action bound π/10 is an angle); hold it instead"
                )));
            }
            active.push(j);
        }
        active.sort_unstable();
        let mut rest = [0.0; MAX_JOINTS];
        for (joint, &value) in &entry.hold {
            let j = index(joint, "hold")?;
            if active.contains(&j) {
                return Err(at(format!("hold gives `{joint}`, which joints says moves")));
            }
            rest[j] = value;
        }
        for (j, &(lo, hi)) in chain.limits().iter().enumerate() {
            let name = &chain.joint_names()[j];
            let value = rest[j];
            let within = value.is_finite() && (lo..=hi).contains(&value);
            if !active.contains(&j) && !within {
                let given = if entry.hold.contains_key(name) {
                    format!("hold.{name} = {value}")
                } else {
                    format!("`{name}` is held at 0 by default")
                };
                return Err(at(format!(
                    "{given}, outside its limits [{lo}, {hi}]: give hold.{name} within them"
                )));
            }
        }
        if !(entry.goal_radius.is_finite() && entry.goal_radius > 0.0) {
            return Err(at(format!(
                "goal_radius = {}: must be a positive number of metres",
                entry.goal_radius
            )));
        }
        let task_space = match entry.task_space.as_deref().unwrap_or("space") {
            "space" => TaskSpace::Space,
            "xy" => TaskSpace::Plane([0, 1]),
            "xz" => TaskSpace::Plane([0, 2]),
            "yz" => TaskSpace::Plane([1, 2]),
            other => {
                return Err(at(format!(
                    "task_space = \"{other}\": allowed are \"space\", \"xy\", \"xz\", \"yz\""
                )));
            }
        };
        // Steps_max by Table 1's rule follows from the widest moving joint's range alone, so a
        // file that leaves it out is held to the same bound as one that states it, here,
        // before anything is measured.
        if entry.steps_max.is_none() {
            let widest = active
                .iter()
                .copied()
                .max_by(|&a, &b| {
                    let range = |j: usize| chain.limits()[j].1 - chain.limits()[j].0;
                    range(a).total_cmp(&range(b))
                })
                .expect("a task moves at least one joint");
            let (lo, hi) = chain.limits()[widest];
            let range = hi - lo;
            let derived = boundary::steps_max_rule(range / crate::condition::MAX_DISPLACEMENT);
            if derived as usize > MAX_STEPS_MAX {
                return Err(at(format!(
                    "Steps_max by Table 1's rule would be {derived}, above the {MAX_STEPS_MAX} \
                     allowed: joint `{}` ranges over [{lo}, {hi}] ({range} rad); narrow its \
                     limits or state steps_max",
                    chain.joint_names()[widest]
                )));
            }
        }
        for (key, value, max) in [
            ("steps_max", entry.steps_max, MAX_STEPS_MAX),
            ("n_train", entry.n_train, MAX_N_TRAIN),
        ] {
            if let Some(v) = value
                && !(1..=max).contains(&v)
            {
                return Err(at(format!("{key} = {v}: allowed are 1 to {max}")));
            }
        }
        let task = Task {
            name: entry.name.clone(),
            source: origin.to_owned(),
            robot: description.name().to_owned(),
            chain: chain.clone(),
            active,
            rest,
            task_space,
            goal_radius: entry.goal_radius,
            steps_max: entry.steps_max,
            n_train: entry.n_train,
        };
        if let TaskSpace::Plane(axes) = task_space {
            let spread = off_plane_spread(&task, axes);
            if spread > 1e-9 {
                return Err(at(format!(
                    "task_space = \"{}\", but the tip leaves that plane (its third coordinate \
                     varies by {spread:.3e} m over the joint ranges); use \"space\" or another \
                     plane",
                    entry.task_space.as_deref().unwrap_or_default()
                )));
            }
        }
        tasks.push(task);
    }
    Ok(tasks)
}

/// How far the tip's coordinate off the plane `axes` varies over the corners and a fixed
/// sample of the moving joints' box.
fn off_plane_spread(task: &Task, axes: [usize; 2]) -> f64 {
    let off = (0..3).find(|i| !axes.contains(i)).unwrap_or(2);
    let limits: Vec<(f64, f64)> = task
        .active
        .iter()
        .map(|&j| task.chain.limits()[j])
        .collect();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut rng = feedfreq_rng::stream(0x706c_616e, 0);
    let mut q = task.rest;
    for i in 0..(1usize << task.dof().min(10)) + 1000 {
        for (k, (&j, &(a, b))) in task.active.iter().zip(&limits).enumerate() {
            let u = if i < 1 << task.dof().min(10) {
                f64::from(u8::from(i >> k & 1 == 1))
            } else {
                feedfreq_rng::unit(&mut rng)
            };
            q[j] = a + (b - a) * u;
        }
        let p = task.chain.position(&q[..task.chain.dof()])[off];
        lo = lo.min(p);
        hi = hi.max(p);
    }
    hi - lo
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = r#"<robot name="planar">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 0 1"/><limit lower="0.5" upper="1" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="l3"/><child link="tip"/>
    <origin xyz="0 0 0.3"/><axis xyz="1 0 0"/><limit lower="0" upper="0.2" effort="1" velocity="1"/></joint>
</robot>"#;

    fn robot_file(tasks: &str) -> String {
        format!("urdf = \"planar.urdf\"\ntip = \"tip\"\n{tasks}")
    }

    fn compile_str(text: &str) -> Result<Vec<Task>, RobotError> {
        compile(text, "robots/planar.toml", |_| Ok(URDF.to_owned()))
    }

    const GOOD: &str = r#"
[[tasks]]
name = "planar2"
joints = ["j2", "j1"]
hold = { j3 = 0.5 }
goal_radius = 0.1
task_space = "xz"
"#;

    #[test]
    fn a_task_is_a_condition() {
        let tasks = compile_str(&robot_file(GOOD)).unwrap();
        let task = &tasks[0];
        assert_eq!(task.dof(), 2);
        let cond = task.condition();
        assert_eq!(cond.active_joint_names(), ["j1", "j2"], "chain order");
        assert_eq!(cond.task_dim(), 2);
        // Upright: the tip is 1.2 m up; j3 = 0.5 turns the held slide's axis, which is at 0.
        let p = cond.tool_point(&[0.0, 0.0]);
        assert!((p - DVec3::new(0.0, 0.0, 1.2)).length() < 1e-15, "{p}");
        // Derived bounds: range 4 rad = 12.7 steps, Steps_max 40.
        assert_eq!(cond.steps_max(), 40);
        assert!(cond.n_train() > 10, "{}", cond.n_train());
        assert!(cond.identity().contains("rest="), "{}", cond.identity());
    }

    #[test]
    fn bad_tasks_are_named_errors() {
        let cases: [(&str, &str); 12] = [
            (
                "name = \"kuka7x\"",
                "may not start with the built-in condition name `kuka7`",
            ),
            ("name = \"a b\"", "name must start with a letter"),
            ("joints = [\"j1\", \"j1\"]", "joints names `j1` twice"),
            ("joints = [\"j9\"]", "`j9`, which is not a movable joint"),
            ("joints = []", "joints is empty"),
            ("joints = [\"slide\"]", "`slide` is prismatic"),
            ("goal_radius = 0.0", "goal_radius = 0: must be a positive"),
            ("goal_radius = -1.0", "must be a positive number"),
            (
                "hold = { j3 = 2.0 }",
                "hold.j3 = 2, outside its limits [0.5, 1]",
            ),
            (
                "hold = { j1 = 0.0 }",
                "hold gives `j1`, which joints says moves",
            ),
            ("task_space = \"xyz\"", "allowed are \"space\", \"xy\""),
            ("task_space = \"xy\"", "the tip leaves that plane"),
        ];
        for (line, want) in cases {
            let key = line.split(' ').next().unwrap();
            let task: String = GOOD
                .lines()
                .filter(|l| !l.starts_with(&format!("{key} ")))
                .chain([line])
                .collect::<Vec<_>>()
                .join("\n");
            let err = compile_str(&robot_file(&task)).unwrap_err().to_string();
            assert!(err.starts_with("robots/planar.toml"), "{err}");
            assert!(err.contains(want), "{line}: {err}");
        }
        let no_hold = GOOD.replace("hold = { j3 = 0.5 }", "");
        let err = compile_str(&robot_file(&no_hold)).unwrap_err().to_string();
        assert!(
            err.contains("`j3` is held at 0 by default, outside its limits"),
            "{err}"
        );
        let err = compile_str("urdf = 3").unwrap_err().to_string();
        assert!(err.contains("not a robot file"), "{err}");
        let err = compile_str(&robot_file(&format!("{GOOD}\ncolour = 1"))).unwrap_err();
        assert!(err.to_string().contains("unknown field `colour`"), "{err}");
        let twice = format!("{GOOD}{GOOD}");
        let err = compile_str(&robot_file(&twice)).unwrap_err().to_string();
        assert!(err.contains("defines this name twice"), "{err}");
        let err = compile_str("urdf = \"planar.urdf\"\ntip = \"l9\"").unwrap_err();
        assert!(
            err.to_string().contains("tip link `l9` does not exist"),
            "{err}"
        );
    }

    #[test]
    fn registering_twice_is_idempotent_and_a_clash_is_an_error() {
        let text = robot_file(&GOOD.replace("planar2", "regtest2"));
        let urdf = |_: &Path| Ok(URDF.to_owned());
        assert_eq!(register_text(&text, "a.toml", urdf).unwrap(), ["regtest2"]);
        assert_eq!(register_text(&text, "a.toml", urdf).unwrap(), ["regtest2"]);
        let cond = Condition::by_name("regtest2").unwrap();
        assert_eq!(cond.name(), "regtest2");
        let other = text.replace("goal_radius = 0.1", "goal_radius = 0.2");
        let err = register_text(&other, "b.toml", urdf)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("already defined, differently, by a.toml"),
            "{err}"
        );
        let err = Condition::by_name("regtest3").unwrap_err().to_string();
        assert!(
            err.contains("regtest2"),
            "unknown names list the registered tasks: {err}"
        );
    }
}
