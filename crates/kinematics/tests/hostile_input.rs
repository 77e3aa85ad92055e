//! No robot description aborts the process: generated mutations of the shipped URDFs and robot
//! files (bytes cut, repeated or replaced by hostile snippets: deep nesting, unclosed tags,
//! non-numbers, huge and non-finite numbers, duplicate names, self-loops, foreign roots) each
//! give `Ok` or a [`RobotError`], never a panic, an abort or more than a second. The number of
//! cases is bounded so that the test stays a few seconds long.

use feedfreq_kinematics::robot;
use feedfreq_kinematics::urdf::{Description, RobotError};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../experiments/robots")
}

/// The shipped robot files with their URDFs' text: (robot file text, URDF text).
fn shipped() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for name in ["panda", "ur5", "iiwa14"] {
        let robot_file = std::fs::read_to_string(robots().join(format!("{name}.toml"))).unwrap();
        let urdf = robot_file
            .lines()
            .find_map(|l| l.strip_prefix("urdf = \""))
            .and_then(|l| l.strip_suffix('"'))
            .unwrap();
        let urdf = std::fs::read_to_string(robots().join(urdf)).unwrap();
        out.push((robot_file, urdf));
    }
    out
}

/// Snippets a hostile or careless file holds.
const SNIPPETS: [&str; 20] = [
    "<a>",
    "</link>",
    "</robot>",
    "<robot name=\"r\">",
    "<!--",
    "<joint name=\"j\" type=\"revolute\"><parent link=\"x\"/><child link=\"x\"/></joint>",
    "<link name=\"panda_link0\"/>",
    "xyz=\"1 foo 2 3\"",
    "xyz=\"NaN 0 0\"",
    "rpy=\"inf 0 1e308\"",
    "lower=\"-1e20\" upper=\"1e20\"",
    "\"",
    ">",
    "<",
    "&amp;",
    "1e308",
    "= [",
    "joints = []",
    "goal_radius = -1",
    "\n[[tasks]]\nname = \"x\"\njoints = [\"panda_joint1\"]\ngoal_radius = 0.1\n",
];

/// One edit of a text: cut a range, repeat a range, or insert a snippet (repeated).
#[derive(Debug, Clone)]
enum Edit {
    Cut(usize, usize),
    Repeat(usize, usize, usize),
    Insert(usize, usize, usize),
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let edit = prop_oneof![
        (any::<usize>(), 0usize..2000).prop_map(|(at, n)| Edit::Cut(at, n)),
        (any::<usize>(), 1usize..200, 1usize..50).prop_map(|(at, n, k)| Edit::Repeat(at, n, k)),
        (any::<usize>(), 0..SNIPPETS.len(), 1usize..3000)
            .prop_map(|(at, s, k)| Edit::Insert(at, s, k)),
    ];
    prop::collection::vec(edit, 1..4)
}

/// `text` with `edits` applied, at char boundaries.
fn apply(text: &str, edits: &[Edit]) -> String {
    let mut text = text.to_owned();
    let boundary = |t: &str, at: usize| {
        let mut at = at % (t.len() + 1);
        while !t.is_char_boundary(at) {
            at -= 1;
        }
        at
    };
    for edit in edits {
        match *edit {
            Edit::Cut(at, n) => {
                let a = boundary(&text, at);
                let b = boundary(&text, (a + n).min(text.len()));
                text.replace_range(a..b.max(a), "");
            }
            Edit::Repeat(at, n, k) => {
                let a = boundary(&text, at);
                let b = boundary(&text, (a + n).min(text.len())).max(a);
                let piece = text[a..b].repeat(k);
                text.insert_str(b, &piece);
            }
            Edit::Insert(at, s, k) => {
                let a = boundary(&text, at);
                text.insert_str(a, &SNIPPETS[s].repeat(k));
            }
        }
    }
    text
}

/// Runs `f`, which must return within a second.
fn timed<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let started = Instant::now();
    let out = f();
    assert!(
        started.elapsed() < Duration::from_secs(1),
        "{what} took {:?}",
        started.elapsed()
    );
    out
}

/// Parses a URDF text and, when it parses, compiles a chain to each of its links.
fn parse_and_compile(text: &str) -> Result<(), RobotError> {
    let description = Description::parse(text, "fuzz.urdf")?;
    for tip in description.links().iter().take(20) {
        let _ = description.chain(None, tip, glam::DVec3::ZERO);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn an_edited_urdf_is_parsed_or_refused(which in 0usize..3, edits in edits()) {
        let (_, urdf) = &shipped()[which];
        let text = apply(urdf, &edits);
        let _ = timed("parsing an edited URDF", || parse_and_compile(&text));
    }

    #[test]
    fn an_edited_robot_file_is_compiled_or_refused(which in 0usize..3, edits in edits(), urdf_edits in edits()) {
        let (robot_file, urdf) = &shipped()[which];
        let text = apply(robot_file, &edits);
        let urdf = apply(urdf, &urdf_edits[..1]);
        let _ = timed("compiling an edited robot file", || {
            robot::check_text(&text, "fuzz.toml", |_: &Path| Ok(urdf.clone()))
        });
    }
}

/// The hostile shapes, each refused with the reason named, fast.
#[test]
fn hostile_urdfs_are_refused_naming_the_problem() {
    let (_, urdf) = &shipped()[1];
    let deep = format!(
        "<robot name=\"x\">{}{}</robot>",
        "<a>".repeat(30_000),
        "</a>".repeat(30_000)
    );
    let joints = format!(
        "<robot name=\"x\"><link name=\"l\"/>{}</robot>",
        "<joint name=\"j\" type=\"fixed\"><parent link=\"l\"/><child link=\"l\"/></joint>"
            .repeat(100_000)
    );
    let first_link = urdf.find("<link name=\"").unwrap();
    let first_joint = urdf.find("<joint name=\"").unwrap();
    let link_name = &urdf[first_link + 12..][..urdf[first_link + 12..].find('"').unwrap()];
    let joint_name = &urdf[first_joint + 13..][..urdf[first_joint + 13..].find('"').unwrap()];
    let origin = urdf.find("xyz=\"").unwrap() + 5;
    let origin_end = origin + urdf[origin..].find('"').unwrap();
    let with_origin = |xyz: &str| format!("{}{xyz}{}", &urdf[..origin], &urdf[origin_end..]);
    let close = urdf.rfind("</robot>").unwrap();
    let before_close = |extra: &str| format!("{}{extra}{}", &urdf[..close], &urdf[close..]);
    for (text, want) in [
        (deep, "nested more than"),
        (joints, "more than 4096 <joint> elements"),
        ("<foo/>".to_owned(), "not a URDF"),
        (with_origin("NaN 0 0"), "finite number"),
        (with_origin("inf 0 0"), "finite number"),
        (with_origin("1e308 0 0"), "finite number"),
        (with_origin("1 foo 2 3"), "finite number"),
        (
            before_close(&format!("<link name=\"{link_name}\"/>")),
            "two links are named",
        ),
        (
            before_close(&format!(
                "<joint name=\"{joint_name}\" type=\"fixed\"><parent link=\"{link_name}\"/>\
                 <child link=\"{link_name}\"/></joint>"
            )),
            "two joints are named",
        ),
        (
            before_close(&format!(
                "<joint name=\"loop\" type=\"fixed\"><parent link=\"{link_name}\"/>\
                 <child link=\"{link_name}\"/></joint>"
            )),
            "both its parent and its child",
        ),
    ] {
        let got = timed(want, || Description::parse(&text, "hostile.urdf")).unwrap_err();
        assert!(
            got.to_string().contains(want) && got.to_string().starts_with("hostile.urdf: "),
            "want `{want}` in `{got}`"
        );
    }
}
