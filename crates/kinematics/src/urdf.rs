//! Robot descriptions in URDF: reading a file (with `urdf-rs`) and compiling the chain from a base
//! link to a tip link into a [`SerialChain`].
//!
//! Supported on the chain: `revolute`, `continuous`, `prismatic` and `fixed` joints; `floating`,
//! `planar` and `spherical` joints are refused. Geometry (`package://` meshes, collision
//! shapes), inertia, transmissions and unknown elements are ignored: only kinematics is read.
//! Joint limits come from the file; a continuous joint, which has none, gets `[-π, π]`.
//!
//! Every error names the file, the element and what is allowed, so that a robot file can be
//! corrected without reading this code.

pub mod screen;

use crate::serial_chain::{Motion, Segment, SerialChain, rpy_rotation, z_to};
use glam::{DMat3, DVec3};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::Path;

/// An error in a robot description or a robot file: where, and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct RobotError {
    /// The file (or the origin given for a string).
    pub file: String,
    /// What is wrong, naming the element and the allowed values.
    pub message: String,
}

impl RobotError {
    pub(crate) fn new(file: &str, message: impl Into<String>) -> Self {
        RobotError {
            file: file.to_owned(),
            message: message.into(),
        }
    }
}

/// A parsed URDF robot: its joints and links, by name.
#[derive(Debug, Clone)]
pub struct Description {
    file: String,
    name: String,
    links: Vec<String>,
    joints: Vec<urdf_rs::Joint>,
    /// Joint index by child link name.
    parent_joint: HashMap<String, usize>,
}

impl Description {
    /// Reads the URDF file at `path`.
    pub fn read(path: &Path) -> Result<Self, RobotError> {
        let file = path.display().to_string();
        let text =
            screen::read_file(path, "the URDF file").map_err(|e| RobotError::new(&file, e))?;
        Self::parse(&text, &file)
    }

    /// Parses URDF text; `file` names it in errors. The text is screened first
    /// ([`screen::screen`]); link and joint names must be unique, and no joint may be its own
    /// parent.
    pub fn parse(text: &str, file: &str) -> Result<Self, RobotError> {
        screen::screen(text).map_err(|e| RobotError::new(file, e))?;
        let robot = urdf_rs::read_from_string(text)
            .map_err(|e| RobotError::new(file, format!("not a URDF robot description: {e}")))?;
        let links: Vec<String> = robot.links.iter().map(|l| l.name.clone()).collect();
        for (kind, names) in [
            ("link", links.clone()),
            (
                "joint",
                robot.joints.iter().map(|j| j.name.clone()).collect(),
            ),
        ] {
            let mut seen = std::collections::HashSet::new();
            if let Some(twice) = names.iter().find(|n| !seen.insert(n.as_str())) {
                return Err(RobotError::new(
                    file,
                    format!("two {kind}s are named `{twice}`: allowed are distinct {kind} names"),
                ));
            }
        }
        let mut parent_joint = HashMap::new();
        for (i, j) in robot.joints.iter().enumerate() {
            if j.parent.link == j.child.link {
                return Err(RobotError::new(
                    file,
                    format!(
                        "joint `{}` has link `{}` as both its parent and its child",
                        j.name, j.child.link
                    ),
                ));
            }
            for link in [&j.parent.link, &j.child.link] {
                if !links.contains(link) {
                    return Err(RobotError::new(
                        file,
                        format!(
                            "joint `{}` names link `{link}`, which the file does not define",
                            j.name
                        ),
                    ));
                }
            }
            if let Some(&other) = parent_joint.get(&j.child.link) {
                let other: &urdf_rs::Joint = &robot.joints[other];
                return Err(RobotError::new(
                    file,
                    format!(
                        "link `{}` is the child of two joints (`{}` and `{}`): a URDF is a tree, \
                         loops are not supported",
                        j.child.link, other.name, j.name
                    ),
                ));
            }
            parent_joint.insert(j.child.link.clone(), i);
        }
        Ok(Description {
            file: file.to_owned(),
            name: robot.name.clone(),
            links,
            joints: robot.joints,
            parent_joint,
        })
    }

    /// The file this description came from.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The robot's `name` attribute.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Link names, in file order.
    pub fn links(&self) -> &[String] {
        &self.links
    }

    fn error(&self, message: impl Into<String>) -> RobotError {
        RobotError::new(&self.file, message)
    }

    /// The root link: the one link that is no joint's child.
    pub fn root(&self) -> Result<&str, RobotError> {
        let roots: Vec<&String> = self
            .links
            .iter()
            .filter(|l| !self.parent_joint.contains_key(*l))
            .collect();
        match roots.as_slice() {
            [one] => Ok(one),
            [] => Err(self.error("every link is some joint's child: the joints form a loop")),
            many => Err(self.error(format!(
                "the links form {} separate trees (roots {}); name the base link",
                many.len(),
                many.iter()
                    .map(|r| format!("`{r}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))),
        }
    }

    fn check_link(&self, role: &str, link: &str) -> Result<(), RobotError> {
        if self.links.iter().any(|l| l == link) {
            return Ok(());
        }
        let mut names: Vec<&str> = self.links.iter().map(String::as_str).collect();
        names.sort_unstable();
        Err(self.error(format!(
            "{role} link `{link}` does not exist; the links are {}",
            names.join(", ")
        )))
    }

    /// The joints from `base` to `tip`, base first.
    fn path(&self, base: &str, tip: &str) -> Result<Vec<&urdf_rs::Joint>, RobotError> {
        self.check_link("base", base)?;
        self.check_link("tip", tip)?;
        let mut path = Vec::new();
        let mut link = tip;
        while link != base {
            let Some(&j) = self.parent_joint.get(link) else {
                return Err(self.error(format!(
                    "tip link `{tip}` is not reachable from base link `{base}` (going up from \
                     the tip ends at `{link}`, a root)"
                )));
            };
            let joint = &self.joints[j];
            path.push(joint);
            if path.len() > self.joints.len() {
                return Err(self.error(format!(
                    "the joints above `{tip}` form a loop (through `{}`)",
                    joint.name
                )));
            }
            link = &joint.parent.link;
        }
        path.reverse();
        Ok(path)
    }

    /// Compiles the chain from `base` (default: the root link) to `tip`, whose tip point is the
    /// tip link's origin moved by `tool` (metres, in the tip link's frame).
    pub fn chain(
        &self,
        base: Option<&str>,
        tip: &str,
        tool: DVec3,
    ) -> Result<SerialChain, RobotError> {
        let base = match base {
            Some(b) => b,
            None => self.root()?,
        };
        let mut segments = Vec::new();
        let mut names = Vec::new();
        let mut limits = Vec::new();
        // The fixed transform accumulated since the last movable joint.
        let (mut rot, mut trans) = (DMat3::IDENTITY, DVec3::ZERO);
        for joint in self.path(base, tip)? {
            let origin_rot = rpy_rotation(joint.origin.rpy.0);
            let origin_trans = DVec3::from_array(joint.origin.xyz.0);
            trans += rot * origin_trans;
            rot *= origin_rot;
            let axis = || -> Result<DVec3, RobotError> {
                let a = DVec3::from_array(joint.axis.xyz.0);
                let n = a.length();
                if !(n.is_finite() && n > 0.0) {
                    return Err(self.error(format!(
                        "joint `{}`: axis {:?} is not a direction (a non-zero vector)",
                        joint.name, joint.axis.xyz.0
                    )));
                }
                Ok(a / n)
            };
            use urdf_rs::JointType as T;
            let (motion, limit) = match joint.joint_type {
                T::Fixed => continue,
                T::Revolute => (Motion::Revolute, self.limit(joint)?),
                T::Continuous => (Motion::Revolute, (-PI, PI)),
                T::Prismatic => (Motion::Prismatic, self.limit(joint)?),
                T::Floating | T::Planar | T::Spherical => {
                    return Err(self.error(format!(
                        "joint `{}` on the chain from `{base}` to `{tip}` is {:?}; allowed are \
                         revolute, continuous, prismatic and fixed",
                        joint.name, joint.joint_type
                    )));
                }
            };
            // Turn the joint's frame so that its axis is z; turn back before what follows.
            let turn = z_to(axis()?);
            segments.push(Segment {
                translation: trans,
                rotation: rot * turn,
                motion,
            });
            names.push(joint.name.clone());
            limits.push(limit);
            (rot, trans) = (turn.transpose(), DVec3::ZERO);
        }
        if segments.is_empty() {
            return Err(self.error(format!("no movable joint between `{base}` and `{tip}`")));
        }
        Ok(SerialChain::new(
            segments,
            trans + rot * tool,
            names,
            limits,
            base.to_owned(),
            tip.to_owned(),
        ))
    }

    fn limit(&self, joint: &urdf_rs::Joint) -> Result<(f64, f64), RobotError> {
        let (lo, hi) = (joint.limit.lower, joint.limit.upper);
        if lo.is_finite() && hi.is_finite() && lo < hi {
            Ok((lo, hi))
        } else {
            Err(self.error(format!(
                "joint `{}`: <limit lower=\"{lo}\" upper=\"{hi}\"> must be finite with lower < \
                 upper (a {:?} joint needs its limits)",
                joint.name, joint.joint_type
            )))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two revolute joints about z, links of 1 m and 0.5 m along x, a fixed tool frame.
    const ARM: &str = r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 2"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="fix" type="fixed">
    <parent link="l2"/><child link="tool"/>
    <origin xyz="0.5 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <gazebo reference="l1"><material>Gazebo/Grey</material></gazebo>
</robot>"#;

    #[test]
    fn compiles_the_chain_and_folds_fixed_joints() {
        let d = Description::parse(ARM, "arm.urdf").unwrap();
        assert_eq!(d.root().unwrap(), "base");
        let c = d.chain(None, "tool", DVec3::new(0.1, 0.0, 0.0)).unwrap();
        assert_eq!(c.joint_names(), ["j1", "j2"]);
        assert_eq!(c.limits()[0], (-3.0, 3.0));
        assert_eq!(c.limits()[1], (-PI, PI));
        // The tool offset is along the tool frame's x, which the fixed yaw turned to the l2 y.
        let p = c.position(&[0.0, 0.0]);
        assert!((p - DVec3::new(1.5, 0.1, 0.1)).length() < 1e-15, "{p}");
        let p = c.position(&[std::f64::consts::FRAC_PI_2, 0.0]);
        assert!((p - DVec3::new(-0.1, 1.5, 0.1)).length() < 1e-15, "{p}");
        // A chain from an inner link.
        let c = d.chain(Some("l1"), "l2", DVec3::ZERO).unwrap();
        assert_eq!(c.dof(), 1);
    }

    fn error_of(text: &str, base: Option<&str>, tip: &str) -> String {
        match Description::parse(text, "bad.urdf") {
            Err(e) => e.to_string(),
            Ok(d) => d.chain(base, tip, DVec3::ZERO).unwrap_err().to_string(),
        }
    }

    #[test]
    fn bad_descriptions_are_named_errors() {
        let cases = [
            ("<robot name='x'><link name='a'/>", None, "a", "not a URDF"),
            (
                ARM,
                None,
                "hand",
                "tip link `hand` does not exist; the links are base, l1, l2, tool",
            ),
            (
                ARM,
                Some("torso"),
                "tool",
                "base link `torso` does not exist",
            ),
            (ARM, Some("l2"), "l1", "not reachable from base link `l2`"),
            (
                ARM,
                Some("l2"),
                "tool",
                "no movable joint between `l2` and `tool`",
            ),
        ];
        for (text, base, tip, want) in cases {
            let err = error_of(text, base, tip);
            assert!(err.starts_with("bad.urdf: "), "{err}");
            assert!(err.contains(want), "{err} does not contain {want}");
        }
        let floating = ARM.replace(r#"type="continuous""#, r#"type="floating""#);
        let err = error_of(&floating, None, "tool");
        assert!(
            err.contains("`j2`") && err.contains("is Floating; allowed are revolute"),
            "{err}"
        );
        let no_limit = ARM.replace(
            r#"<limit lower="-3" upper="3" effort="1" velocity="1"/>"#,
            "",
        );
        let err = error_of(&no_limit, None, "tool");
        assert!(err.contains("joint `j1`: <limit"), "{err}");
        let zero_axis = ARM.replace(r#"<axis xyz="0 0 2"/>"#, r#"<axis xyz="0 0 0"/>"#);
        assert!(error_of(&zero_axis, None, "tool").contains("is not a direction"));
        let two_parents = ARM.replace(
            r#"<parent link="l2"/><child link="tool"/>"#,
            r#"<parent link="l2"/><child link="l1"/>"#,
        );
        let err = error_of(&two_parents, None, "tool");
        assert!(err.contains("child of two joints"), "{err}");
        let unknown = ARM.replace(r#"<child link="tool"/>"#, r#"<child link="wheel"/>"#);
        assert!(error_of(&unknown, None, "tool").contains("names link `wheel`"));
    }
}
