//! Forward kinematics against every reference pose of `shared/reference/fk_poses.json` (copied to
//! `tests/data/`; computed there by two independent chains), to 1e-9 m.

use feedfreq_kinematics::{Condition, NaoTool, Side};
use serde_json::Value;

#[test]
fn every_reference_pose_to_a_nanometre() {
    let text = include_str!("data/fk_poses.json");
    let doc: Value = serde_json::from_str(text).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 86);
    let mut checked = 0;
    for case in cases {
        let robot = case["robot"].as_str().unwrap();
        let dof = case["dof"].as_u64().unwrap();
        let base = match robot {
            "NAO" => format!("nao{dof}"),
            _ => format!("kuka{dof}"),
        };
        let mut cond = Condition::by_name(&base).unwrap();
        if robot == "NAO" {
            cond = cond
                .with_side(match case["arm"].as_str().unwrap() {
                    "left" => Side::Left,
                    _ => Side::Right,
                })
                .with_tool(match case["tool"].as_str().unwrap() {
                    "hand" => NaoTool::Hand,
                    _ => NaoTool::Wrist,
                });
        }
        let q: Vec<f64> = case["q"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let want: Vec<f64> = case["ee_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let names: Vec<&str> = case["active_joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        for (ours, theirs) in cond.active_joint_names().iter().zip(&names) {
            assert!(theirs.ends_with(ours), "{theirs} vs {ours}");
        }
        let p = cond.tool_point(&q);
        let err =
            ((p.x - want[0]).powi(2) + (p.y - want[1]).powi(2) + (p.z - want[2]).powi(2)).sqrt();
        assert!(
            err < 1e-9,
            "{}: {} q={q:?}: got {p}, want {want:?}",
            base,
            case["note"],
        );
        assert_eq!(
            cond.within_limits(&q),
            case["within_limits"].as_bool().unwrap(),
            "limits flag {}",
            case["note"]
        );
        checked += 1;
    }
    assert_eq!(checked, 86);
}
