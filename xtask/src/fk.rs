//! `cargo xtask fk`: forward kinematics of one configuration, for poking at the chains.

use anyhow::{Result, bail};
use feedfreq_kinematics::{Condition, NaoTool, Side};

#[derive(clap::Args, Debug)]
pub struct FkArgs {
    /// Condition name (nao2, nao4, kuka2, kuka4, kuka7, nao4-alt).
    #[arg(long)]
    condition: String,
    /// The moving joints in chain order, radians, comma separated.
    #[arg(long, allow_hyphen_values = true)]
    joints: String,
    /// NAO only: which arm.
    #[arg(long, value_parser = ["left", "right"])]
    arm: Option<String>,
    /// NAO only: which tool point.
    #[arg(long, value_parser = ["hand", "wrist"])]
    tool: Option<String>,
}

pub fn run(args: &FkArgs) -> Result<()> {
    let mut cond = Condition::by_name(&args.condition)?;
    let is_nao = cond.name().starts_with("nao");
    if !is_nao && (args.arm.is_some() || args.tool.is_some()) {
        bail!(
            "--arm and --tool apply to NAO conditions only, not `{}`",
            cond.name()
        );
    }
    if let Some(arm) = &args.arm {
        cond = cond.with_side(if arm == "left" {
            Side::Left
        } else {
            Side::Right
        });
    }
    if let Some(tool) = &args.tool {
        cond = cond.with_tool(if tool == "hand" {
            NaoTool::Hand
        } else {
            NaoTool::Wrist
        });
    }
    let names = cond.active_joint_names().join(",");
    let mut q = Vec::new();
    for part in args.joints.split(',') {
        match part.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => q.push(x),
            _ => bail!(
                "--joints: `{part}` is not a finite number (radians, comma separated: {names})"
            ),
        }
    }
    if q.len() != cond.dof() {
        bail!(
            "--joints: {} needs {} values ({names}), got {}",
            cond.name(),
            cond.dof(),
            q.len()
        );
    }
    let p = cond.tool_point(&q);
    println!("{:?} {:?} {:?}", p.x, p.y, p.z);
    if !cond.within_limits(&q) {
        eprintln!("note: the configuration lies outside the joint limits (evaluated as given)");
    }
    Ok(())
}
