//! Robot files end to end: `xtask conditions` lists their tasks, `xtask fk --urdf` equals
//! pinocchio on URDFs the code was not written against, a Panda task trains, and bad robot files
//! are one clear error each.

use crate::common::{Scratch, files, reproduce_report, run_ok, sources, xtask};
use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn conditions_lists_the_paper_and_the_robot_files() {
    let out = run_ok(xtask().arg("conditions"));
    let text = stdout(&out);
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(2)
        .map(|l| l.trim_matches('|').split(" | ").map(str::trim).collect())
        .collect();
    let row = |name: &str| rows.iter().find(|r| r[0] == name).cloned();
    assert_eq!(
        row("kuka7").unwrap()[1..6],
        ["7", "3-D", "0.15", "60", "2600"]
    );
    let panda2 = row("panda2").expect("panda2 listed");
    assert_eq!(panda2[1..4], ["2", "2-D", "0.15"]);
    assert!(
        panda2[6].contains("experiments/robots/panda.toml"),
        "{panda2:?}"
    );
    for name in ["panda7", "ur5-6", "iiwa7"] {
        assert!(row(name).is_some(), "{name} missing from\n{text}");
    }
    // iiwa7 is kuka7 through the URDF path, bounds and all.
    assert_eq!(row("iiwa7").unwrap()[1..6], row("kuka7").unwrap()[1..6]);
}

#[test]
fn fk_of_unseen_urdfs_equals_pinocchio() {
    let doc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(repo().join("crates/kinematics/tests/data/urdf_fk.json")).unwrap(),
    )
    .unwrap();
    let mut checked = 0;
    for case in doc["cases"].as_array().unwrap() {
        let urdf = case["urdf"].as_str().unwrap();
        if !urdf.contains("random-") {
            continue;
        }
        // `fk` prints the tip link's origin: these cases have no tool offset.
        assert!(
            case["tool"]
                .as_array()
                .unwrap()
                .iter()
                .all(|x| x.as_f64() == Some(0.0))
        );
        for (q, want) in case["q"]
            .as_array()
            .unwrap()
            .iter()
            .zip(case["p"].as_array().unwrap())
            .take(3)
        {
            let joints: Vec<String> = q
                .as_array()
                .unwrap()
                .iter()
                .map(|x| format!("{:?}", x.as_f64().unwrap()))
                .collect();
            let out = run_ok(xtask().args([
                "fk",
                "--urdf",
                repo().join(urdf).to_str().unwrap(),
                "--tip",
                case["tip"].as_str().unwrap(),
                "--base",
                case["base"].as_str().unwrap(),
                "--joints",
                &joints.join(","),
            ]));
            let p: Vec<f64> = stdout(&out)
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            let want: Vec<f64> = want
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let err = p
                .iter()
                .zip(&want)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(err < 1e-9, "{urdf}: {p:?} vs pinocchio {want:?}");
            checked += 1;
        }
    }
    assert_eq!(checked, 12);
}

/// With its own committed set (`experiments/hyperparams/panda2.toml`), as a fresh clone has it.
#[test]
fn a_panda_task_trains() {
    let dir = Scratch::new("panda-train");
    let csv = dir.path().join("curve.csv");
    run_ok(xtask().args([
        "train",
        "--condition",
        "panda2",
        "--ask-likelihood",
        "0.5",
        "--seed",
        "1",
        "--epochs",
        "2",
        "--out",
        csv.to_str().unwrap(),
    ]));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.lines().count() >= 3, "{text}");
}

/// Each bad robot file in a `--robots` folder: one error naming the file and what is wrong.
#[test]
fn bad_robot_files_are_clear_errors() {
    let base = "urdf = \"../../experiments/robots/ur5/ur5_joint_limited_robot.urdf\"\nbase = \"base_link\"\ntip = \"tool0\"\n";
    let task = "[[tasks]]\nname = \"myarm\"\njoints = [\"elbow_joint\"]\ngoal_radius = 0.1\n";
    for (text, want) in [
        (format!("{base}{task}"), ""),
        (
            format!("{}{task}", base.replace("tool0", "hand")),
            "tip link `hand` does not exist",
        ),
        (
            format!("{}{task}", base.replace("ur5_joint", "nope")),
            "cannot read",
        ),
        (
            format!(
                "{base}{}",
                task.replace("elbow_joint\"", "elbow_joint\", \"elbow_joint\"")
            ),
            "joints names `elbow_joint` twice",
        ),
        (
            format!("{base}{}", task.replace("0.1", "-0.1")),
            "goal_radius = -0.1: must be a positive",
        ),
        (
            format!("{base}{}", task.replace("elbow_joint", "knee")),
            "`knee`, which is not a movable joint",
        ),
        (
            format!("{base}{}", task.replace("myarm", "kuka7b")),
            "may not start with the built-in",
        ),
        (
            format!("{base}{task}hold = {{ wrist_1_joint = 9.0 }}\n"),
            "hold.wrist_1_joint = 9, outside its limits",
        ),
    ] {
        let dir = Scratch::new("robots");
        let sub = dir.path().join("a").join("b");
        std::fs::create_dir_all(&sub).unwrap();
        // The URDF path is relative to the robot file: point it into the repository.
        let text = text.replace(
            "../../experiments",
            repo().join("experiments").to_str().unwrap(),
        );
        std::fs::write(sub.join("myarm.toml"), text).unwrap();
        let out = xtask()
            .args(["fk", "--condition", "myarm", "--joints", "0.5", "--robots"])
            .arg(&sub)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        if want.is_empty() {
            assert!(out.status.success(), "{stderr}");
            continue;
        }
        assert!(!out.status.success());
        assert!(
            stderr.contains("myarm.toml") && stderr.contains(want),
            "{want}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

/// A results folder remembers the task each of its runs was trained on: after an edit of the
/// robot's URDF (one link length) or of its robot file (the goal radius), rerunning the spec
/// sets the old runs aside and trains every run again, none taken from the folder or from
/// `shared-runs/`; and `shared-runs/` holds each geometry's runs under that geometry's hashes
/// only, so a fresh folder on either geometry reproduces that geometry's table.
#[test]
fn an_edited_robot_file_retrains_its_runs_and_shares_none_across_geometries() {
    let scratch = Scratch::new("edited-robot");
    let robots = scratch.path().join("robots");
    std::fs::create_dir_all(robots.join("arm")).unwrap();
    let urdf =
        std::fs::read_to_string(repo().join("experiments/robots/ur5/ur5_joint_limited_robot.urdf"))
            .unwrap();
    let forearm = "xyz=\"0.0 0.0 0.39225\"";
    assert_eq!(urdf.matches(forearm).count(), 1);
    let robot_file = "urdf = \"arm/arm.urdf\"\nbase = \"base_link\"\ntip = \"tool0\"\n\
        [[tasks]]\nname = \"myarm2\"\njoints = [\"shoulder_lift_joint\", \"elbow_joint\"]\n\
        goal_radius = 0.15\ntask_space = \"xz\"\nsteps_max = 20\nn_train = 20\n";
    let spec_text = |name: &str| {
        format!(
            "name = \"{name}\"\nkind = \"effect-table\"\nconditions = [\"myarm2\"]\n\
             ask_likelihoods = [0.0, 0.5]\nseeds = 2\nepochs = 1\ndataset_seed = 0\n\
             outputs = [\"csv\"]\n[thresholds]\nmyarm2 = [50]\n[hyperparams]\nmyarm2 = {:?}\n",
            repo()
                .join("experiments/hyperparams/kuka2.toml")
                .to_str()
                .unwrap()
        )
    };
    for name in ["edited", "fresh"] {
        std::fs::write(scratch.path().join(format!("{name}.toml")), spec_text(name)).unwrap();
    }
    let results = scratch.path().join("results");
    let empty_archive = scratch.path().join("no-archive");
    // `reproduce NAME` on the robot files as they are now: its sources and its table.
    let run = |name: &str| {
        let args = [
            "--robots",
            robots.to_str().unwrap(),
            "--archive",
            empty_archive.to_str().unwrap(),
            "--jobs",
            "2",
        ];
        let report = reproduce_report(
            &scratch.path().join(format!("{name}.toml")),
            &results,
            &args,
        );
        let table =
            std::fs::read_to_string(results.join(format!("{name}/paper/{name}.csv"))).unwrap();
        (sources(&report), table)
    };
    let set_robot = |urdf_text: &str, robot_text: &str| {
        std::fs::write(robots.join("arm/arm.urdf"), urdf_text).unwrap();
        std::fs::write(robots.join("myarm.toml"), robot_text).unwrap();
    };

    set_robot(&urdf, robot_file);
    let (first, original_table) = run("edited");
    assert_eq!(first, (0, 0, 0, 4));
    assert_eq!(
        run("edited").0,
        (4, 0, 0, 0),
        "an unchanged robot reuses its runs"
    );

    // A longer forearm: every run trains again, none from the folder or shared-runs.
    let longer = urdf.replace(forearm, "xyz=\"0.0 0.0 0.45\"");
    set_robot(&longer, robot_file);
    let (after_urdf_edit, longer_table) = run("edited");
    assert_eq!(after_urdf_edit, (0, 0, 0, 4));
    let aside = |dir: &std::path::Path| {
        files(dir)
            .iter()
            .filter(|(p, _)| p.to_string_lossy().contains(".rejected-"))
            .count()
    };
    assert_eq!(aside(&results.join("edited/paper")), 4);

    // A wider goal zone in the robot file: the same.
    set_robot(
        &longer,
        &robot_file.replace("goal_radius = 0.15", "goal_radius = 0.2"),
    );
    assert_eq!(run("edited").0, (0, 0, 0, 4));

    // Each geometry's runs are in shared-runs/ under its own hashes: a fresh folder on the
    // original robot takes its 4 runs from there and gives the original table; so does one on
    // the longer forearm.
    set_robot(&urdf, robot_file);
    let (fresh, table) = run("fresh");
    assert_eq!(fresh, (0, 4, 0, 0));
    assert_eq!(
        table.replace("fresh", "edited"),
        original_table,
        "shared-runs gave the original robot another geometry's runs"
    );
    std::fs::remove_dir_all(results.join("fresh")).unwrap();
    set_robot(&longer, robot_file);
    let (fresh, table) = run("fresh");
    assert_eq!(fresh, (0, 4, 0, 0));
    assert_eq!(table.replace("fresh", "edited"), longer_table);
}

/// Each hostile URDF in a `--robots` folder stops a command with exit code 1 and one line
/// naming the robot file and the problem, in under two seconds: no stack overflow, no blocked
/// read, no number read other than as written, no Steps_max beyond the stated bound.
#[test]
fn hostile_urdfs_fail_in_one_line_without_an_abort() {
    let urdf =
        std::fs::read_to_string(repo().join("experiments/robots/ur5/ur5_joint_limited_robot.urdf"))
            .unwrap();
    let origin = "xyz=\"0.0 0.0 0.39225\"";
    let elbow_limits = "lower=\"-3.14159265359\" upper=\"3.14159265359\" velocity=\"3.15\"/>\n    <dynamics damping=\"0.0\" friction=\"0.0\"/>\n  </joint>\n  <link name=\"forearm_link\">";
    assert!(urdf.contains(origin) && urdf.contains(elbow_limits));
    let close = urdf.rfind("</robot>").unwrap();
    let before_close = |extra: &str| format!("{}{extra}{}", &urdf[..close], &urdf[close..]);
    let deep = format!(
        "<robot name=\"x\">{}{}</robot>",
        "<a>".repeat(30_000),
        "</a>".repeat(30_000)
    );
    let cases: Vec<(&str, Option<String>, &str)> = vec![
        ("deep", Some(deep), "nested more than"),
        (
            "nan",
            Some(urdf.replace(origin, "xyz=\"NaN 0 0\"")),
            "xyz=\"NaN 0 0\"",
        ),
        (
            "inf",
            Some(urdf.replace(origin, "xyz=\"0 inf 0\"")),
            "xyz=\"0 inf 0\"",
        ),
        (
            "huge",
            Some(urdf.replace(origin, "xyz=\"1e308 0 0\"")),
            "xyz=\"1e308 0 0\"",
        ),
        (
            "tokens",
            Some(urdf.replace(origin, "xyz=\"1 foo 2 3\"")),
            "xyz=\"1 foo 2 3\"",
        ),
        (
            "dup-link",
            Some(before_close("<link name=\"tool0\"/>")),
            "two links are named `tool0`",
        ),
        (
            "dup-joint",
            Some(before_close(
                "<link name=\"extra\"/><joint name=\"elbow_joint\" type=\"fixed\"><parent link=\"tool0\"/><child link=\"extra\"/></joint>",
            )),
            "two joints are named `elbow_joint`",
        ),
        (
            "self-loop",
            Some(before_close(
                "<joint name=\"loop\" type=\"fixed\"><parent link=\"tool0\"/><child link=\"tool0\"/></joint>",
            )),
            "both its parent and its child",
        ),
        ("foo", Some("<foo/>".to_owned()), "not a URDF"),
        ("fifo", None, "not a regular file"),
        (
            "wide-limits",
            Some(urdf.replace(
                elbow_limits,
                &elbow_limits.replace(
                    "-3.14159265359\" upper=\"3.14159265359",
                    "-1000\" upper=\"1000",
                ),
            )),
            "Steps_max by Table 1's rule would be",
        ),
    ];
    for (tag, text, want) in cases {
        let dir = Scratch::new(&format!("hostile-{tag}"));
        let urdf_path = dir.path().join("arm.urdf");
        match text {
            Some(text) => std::fs::write(&urdf_path, text).unwrap(),
            None => {
                let made = std::process::Command::new("mkfifo")
                    .arg(&urdf_path)
                    .status()
                    .unwrap();
                assert!(made.success());
            }
        }
        // No steps_max: the wide-limits case derives it.
        std::fs::write(
            dir.path().join("myarm.toml"),
            "urdf = \"arm.urdf\"\nbase = \"base_link\"\ntip = \"tool0\"\n[[tasks]]\nname = \"myarm\"\njoints = [\"shoulder_lift_joint\", \"elbow_joint\"]\ngoal_radius = 0.15\ntask_space = \"xz\"\nn_train = 10\n",
        )
        .unwrap();
        let started = std::time::Instant::now();
        let out = xtask()
            .args(["conditions", "--robots"])
            .arg(dir.path())
            .output()
            .unwrap();
        let took = started.elapsed();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{tag}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{tag}: {stderr}");
        assert!(
            stderr.contains("myarm.toml") && stderr.contains(want),
            "{tag}: want `{want}` in {stderr}"
        );
        assert!(
            took < std::time::Duration::from_secs(2),
            "{tag} took {took:?}"
        );
    }
}
