//! Table 3 after a multiple-comparison correction, the paper's cells and ours side by side, and
//! which of the paper's significant cells 20 agents detect unreliably.
//!
//! The paper prints 50 or 60 unadjusted rank-sum tests per condition and only their significance
//! level (◆ p < 0.05, ★ p < 0.001; Results, Table 3), so its cells can be adjusted in bounds only.
//! With `m` cells in a condition and `k★` ★ cells, the ★ cells are the `k★` smallest p-values:
//!
//! - Benjamini–Hochberg rejects every rank `i ≤ max{i : p₍ᵢ₎ ≤ α·i/m}`; since `p₍ₖ★₎ < 0.001`,
//!   all ★ cells survive for certain when `0.001 ≤ α·k★/m`, and otherwise none does for certain
//!   (every smaller rank has a smaller bound).
//! - Holm steps down from `p₍₁₎ < α/m`; all ★ cells survive for certain when `0.001 ≤ α/m`
//!   (m ≤ 50 at α = 0.05), and otherwise none does for certain.
//!
//! A ◆ cell (0.001 ≤ p < 0.05) may or may not survive: the table cannot tell. Our own cells are
//! counted from the robust table ([`RobustTable`]: Holm and BH over the condition's cells).
//! Power is the rank-sum test's with 20 agents per L, simulated from *our* samples of the cell
//! (`feedfreq_stats::power`): a paper cell listed as underpowered is one where the effect our
//! agents show there is detected less than 80 % of the time with the paper's 20 agents.

use super::{L_COLUMNS, Level, PaperComparison, TABLE3};
use feedfreq_stats::effect_table::{P_HIGHLY, P_SIGNIFICANT};
use feedfreq_stats::robust_table::RobustTable;
use std::fmt::Write as _;

/// The power a cell needs to count as reliably detected (the paper's agents per L: 20).
pub const TARGET_POWER: f64 = 0.8;

/// One of the paper's significant cells where our samples give less than [`TARGET_POWER`].
#[derive(Clone, Debug, PartialEq)]
pub struct Underpowered {
    /// The row label (`10`, `best`).
    pub threshold: String,
    /// The L label.
    pub label: String,
    /// The paper's effect, percentage points.
    pub paper_effect_pp: f64,
    /// The paper's marker.
    pub paper_level: Level,
    /// Our effect and the power of the rank-sum test with our agents per L.
    pub effect_pp: f64,
    /// The power of the rank-sum test with our agents per L, for our observed samples.
    pub power: f64,
}

/// One condition of the corrected view.
#[derive(Clone, Debug, PartialEq)]
pub struct CorrectedCondition {
    /// Ours (a variant keeps its name, `nao4-wrist`); the paper's is [`Self::paper_condition`].
    pub condition: String,
    /// The paper's condition it is compared with.
    pub paper_condition: String,
    /// The paper's cells in this condition (its whole table: rows × 10 L), its ◆ and ★ cells.
    pub paper_cells: usize,
    /// The paper's ◆ cells in it.
    pub paper_significant: usize,
    /// The paper's ★ cells in it.
    pub paper_highly: usize,
    /// The paper's cells certain to survive BH / Holm at α = 0.05 (module docs).
    pub paper_certain_bh: usize,
    /// The paper's cells certain to survive Holm at α = 0.05.
    pub paper_certain_holm: usize,
    /// Our cells of the condition (its robust family), significant raw, after Holm, after BH.
    pub cells: usize,
    /// Of ours, significant before adjustment.
    pub significant: usize,
    /// Of ours, significant after Holm.
    pub after_holm: usize,
    /// Of ours, significant after Benjamini–Hochberg.
    pub after_bh: usize,
    /// Of our significant cells, those with power below [`TARGET_POWER`] at our agents per L.
    pub significant_underpowered: usize,
    /// The paper's significant cells (that we also have) where our power is below the target.
    pub paper_underpowered: Vec<Underpowered>,
}

/// The corrected view of every condition that `cmp` compares with the paper, in its order.
pub fn corrected(cmp: &PaperComparison, robust: &RobustTable) -> Vec<CorrectedCondition> {
    let mut out: Vec<CorrectedCondition> = Vec::new();
    for row in &cmp.rows {
        if out.last().is_some_and(|c| c.condition == row.condition) {
            continue;
        }
        let Some(paper_condition) = feedfreq_kinematics::paper_condition(&row.condition) else {
            continue;
        };
        out.push(condition(cmp, robust, &row.condition, paper_condition));
    }
    out
}

fn condition(
    cmp: &PaperComparison,
    robust: &RobustTable,
    condition: &str,
    paper_condition: &str,
) -> CorrectedCondition {
    let rows: Vec<_> = TABLE3
        .iter()
        .filter(|r| r.condition == paper_condition)
        .collect();
    let paper: Vec<_> = rows.iter().flat_map(|r| r.cells.iter().flatten()).collect();
    let paper_cells = L_COLUMNS.len() * rows.len();
    let paper_highly = paper.iter().filter(|c| c.level == Level::Highly).count();
    // Every ★ p lies below P_HIGHLY: the bounds of the module docs.
    let m = paper_cells as f64;
    let certain = |bound: f64| if P_HIGHLY <= bound { paper_highly } else { 0 };
    let certain_bh = certain(P_SIGNIFICANT * paper_highly as f64 / m);
    let certain_holm = certain(P_SIGNIFICANT / m);
    let ours: Vec<_> = robust
        .cells
        .iter()
        .filter(|c| c.condition == condition)
        .collect();
    let (_, significant, after_holm, after_bh) = robust
        .survivors()
        .into_iter()
        .find(|s| s.0 == condition)
        .unwrap_or_default();
    let mut paper_underpowered = Vec::new();
    for row in cmp.rows.iter().filter(|r| r.condition == condition) {
        let threshold = row.threshold.label();
        for cell in &row.cells {
            let Some(p) = cell.paper else { continue };
            let Some(r) = ours
                .iter()
                .find(|c| c.threshold == threshold && c.label == cell.label)
            else {
                continue;
            };
            if r.power < TARGET_POWER {
                paper_underpowered.push(Underpowered {
                    threshold: threshold.clone(),
                    label: cell.label.clone(),
                    paper_effect_pp: p.effect_pp,
                    paper_level: p.level,
                    effect_pp: r.effect_pp,
                    power: r.power,
                });
            }
        }
    }
    CorrectedCondition {
        condition: condition.into(),
        paper_condition: paper_condition.into(),
        paper_cells,
        paper_significant: paper.len(),
        paper_highly,
        paper_certain_bh: certain_bh,
        paper_certain_holm: certain_holm,
        cells: ours.len(),
        significant,
        after_holm,
        after_bh,
        significant_underpowered: ours
            .iter()
            .filter(|c| c.p_value < P_SIGNIFICANT && c.power < TARGET_POWER)
            .count(),
        paper_underpowered,
    }
}

/// The section `<spec>-vs-paper.md` ends with: the counts per condition, then the paper's
/// underpowered cells.
pub fn to_markdown(view: &[CorrectedCondition]) -> String {
    let mut s = String::from(
        "\n## After a multiple-comparison correction (α = 0.05, family: one condition's cells)\n\n\
         The paper prints significance levels only, so its cells are adjusted in bounds: a ★ \
         cell (p < 0.001) is certain to survive Benjamini–Hochberg when 0.001 ≤ 0.05·k★/m and \
         Holm when 0.001 ≤ 0.05/m (m cells, k★ of them ★); whether a ◆ cell survives cannot be \
         told. Power: the rank-sum test's with our agents per L, simulated from our samples of \
         the cell.\n\n\
         | condition | paper: cells | significant (★) | certain after BH | certain after Holm | ours: cells | significant | after Holm | after BH | significant with power < 0.8 | paper's significant cells with our power < 0.8 |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in view {
        let _ = writeln!(
            s,
            "| {} | {} | {} ({}) | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.condition,
            c.paper_cells,
            c.paper_significant,
            c.paper_highly,
            c.paper_certain_bh,
            c.paper_certain_holm,
            c.cells,
            c.significant,
            c.after_holm,
            c.after_bh,
            c.significant_underpowered,
            c.paper_underpowered.len()
        );
    }
    for c in view.iter().filter(|c| !c.paper_underpowered.is_empty()) {
        let _ = write!(
            s,
            "\n{}: the paper's significant cells that 20 agents detect less than 80 % of the \
             time from our samples (failure rate, L: the paper's effect / ours, power):\n\n",
            c.condition
        );
        for u in &c.paper_underpowered {
            let _ = writeln!(
                s,
                "- {}, L = {}: {:+.2}{} / {:+.2}, {:.2}",
                u.threshold,
                u.label,
                u.paper_effect_pp,
                u.paper_level.marker(),
                u.effect_pp,
                u.power
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::compare;
    use feedfreq_stats::bootstrap::Interval;
    use feedfreq_stats::effect_table::{Cell, EffectTable, Row};
    use feedfreq_stats::robust_table::RobustCell;
    use feedfreq_stats::threshold::Threshold;

    fn cell(label: &str, effect_pp: f64, p_value: f64) -> Cell {
        Cell {
            label: label.into(),
            effect_pp,
            p_value,
        }
    }

    fn robust(condition: &str, threshold: &str, label: &str, p: f64, power: f64) -> RobustCell {
        let interval = Interval {
            estimate: 0.5,
            low: 0.5,
            high: 0.5,
        };
        RobustCell {
            condition: condition.into(),
            threshold: threshold.into(),
            label: label.into(),
            agents: (20, 20),
            effect_pp: -1.0,
            p_value: p,
            p_holm: (p * 50.0).min(1.0),
            p_bh: (p * 2.0).min(1.0),
            poi: interval,
            iqm_difference_pp: interval,
            power,
            agents_needed: None,
        }
    }

    /// nao2's 10 % row, ours: L = 0.1 significant, the rest not.
    fn nao2_view(power_01: f64) -> CorrectedCondition {
        let columns: Vec<String> = crate::paper::L_COLUMNS
            .iter()
            .map(|s| s.to_string())
            .collect();
        let cells: Vec<Cell> = columns
            .iter()
            .enumerate()
            .map(|(i, l)| {
                if i == 0 {
                    cell(l, -3.0, 0.01)
                } else {
                    cell(l, 0.0, 0.5)
                }
            })
            .collect();
        let table = EffectTable {
            columns: columns.clone(),
            rows: vec![Row {
                condition: "nao2".into(),
                threshold: Threshold::Rate(0.1),
                reference_steps: None,
                cells: Some(cells),
            }],
        };
        let cmp = compare(&table).expect("nao2's 10 % row is the paper's");
        let mut rt = RobustTable::default();
        for (i, l) in columns.iter().enumerate() {
            let (p, power) = if i == 0 { (0.01, power_01) } else { (0.5, 0.9) };
            rt.cells.push(robust("nao2", "10", l, p, power));
        }
        let view = corrected(&cmp, &rt);
        assert_eq!(view.len(), 1);
        view.into_iter().next().unwrap()
    }

    #[test]
    fn the_papers_star_cells_survive_in_bounds_by_family_size() {
        let v = nao2_view(0.9);
        // nao2: 5 rows, 39 significant cells of which 26 are ★ (Table 3 as transcribed).
        assert_eq!((v.paper_cells, v.paper_significant), (50, 39));
        let star = TABLE3
            .iter()
            .filter(|r| r.condition == "nao2")
            .flat_map(|r| r.cells.iter().flatten())
            .filter(|c| c.level == Level::Highly)
            .count();
        assert_eq!(v.paper_highly, star);
        // m = 50: 0.05 / 50 = 0.001, so Holm's first step takes any p < 0.001.
        assert_eq!((v.paper_certain_bh, v.paper_certain_holm), (star, star));
        // kuka7's 60 cells: 0.05 / 60 < 0.001, Holm is not certain; BH is (45 ★).
        let k = condition(
            &PaperComparison::default(),
            &RobustTable::default(),
            "kuka7",
            "kuka7",
        );
        assert_eq!(k.paper_cells, 60);
        assert!(k.paper_highly > 2);
        assert_eq!(
            (k.paper_certain_bh, k.paper_certain_holm),
            (k.paper_highly, 0)
        );
    }

    #[test]
    fn ours_are_counted_from_the_robust_family_and_low_power_paper_cells_listed() {
        let v = nao2_view(0.5);
        assert_eq!((v.cells, v.significant), (10, 1));
        // p = 0.01: Holm (× 50) loses it, BH (× 2) keeps it.
        assert_eq!((v.after_holm, v.after_bh), (0, 1));
        assert_eq!(v.significant_underpowered, 1);
        // Every one of the paper's 10 % cells is significant; only L = 0.1 has power < 0.8.
        assert_eq!(v.paper_underpowered.len(), 1);
        let u = &v.paper_underpowered[0];
        assert_eq!((u.threshold.as_str(), u.label.as_str()), ("10", "0.1"));
        assert_eq!((u.paper_effect_pp, u.power), (-16.55, 0.5));
        let v = nao2_view(0.95);
        assert!(v.paper_underpowered.is_empty());
        assert_eq!(v.significant_underpowered, 0);
    }
}
