//! The paper's conclusions as checks on one set's results, so that across hyperparameter sets
//! ([`crate::sets`]) each conclusion can be said to hold for most, some or none of them.
//!
//! Each [`Conclusion`] reads either the set's effect table (our Table 3 rows) or its late
//! divergence at L = 0 and at the highest L. The paper's own verdict comes from the same check
//! run on its Table 3 ([`crate::paper::TABLE3`]) where the conclusion is about table cells, and
//! from its text (the passage cited per conclusion) where it is about divergence, which the table
//! does not show. The checks, in the order [`CONCLUSIONS`] lists them:
//!
//! - **early benefit**: at the first (earliest) threshold some L > 0 is significantly better
//!   than L = 0 (Discussion: the paper finds early feedback beneficial in every condition but
//!   KUKA 2 DoF).
//! - **medium L early**: at the second threshold, the one the paper's task-complexity figure
//!   reads the best early L at (Discussion), L = 0.5 is significantly better than L = 0.
//! - **late detriment of high L**: at the last (strictest) threshold some L ≥ 0.9 is
//!   significantly worse than L = 0.
//! - **high L not worse in the long run**: in the "best" row no L ≥ 0.9 is significantly worse
//!   (Discussion: in the long run high L helps or matches the best L everywhere but NAO 4 DoF).
//! - **L = 0 diverges**: at least one L = 0 agent that learned (its best below
//!   [`feedfreq_stats::divergence::STUCK_BEST`]) rises by
//!   [`feedfreq_stats::divergence::DIVERGED_RISE`] or more after its best (Discussion: low L
//!   agents diverge "after reaching an initial local optimum" in every condition but KUKA 4
//!   DoF; an agent that never learned has no optimum to diverge from).
//! - **high L protects**: where an L = 0 agent that learned diverges, a smaller share of the
//!   highest L's agents that learned diverges (Discussion: high L agents do not diverge in KUKA
//!   7, NAO 2 and KUKA 2 DoF; Results, NAO 4 DoFs: there the higher L diverge after an earlier
//!   best). Both shares leave the stuck agents out
//!   ([`feedfreq_stats::divergence::STUCK_BEST`]): an L whose agents never learn has nothing
//!   to lose, so it cannot tell (docs/SETS.md, "Other good sets of nao4, kuka7
//!   and kuka4").
//! - **divergence after the horizon**: where L = 0 diverges, no diverged L = 0 agent had its
//!   best within the search's horizon (Discussion: wherever divergence occurs, the paper sees
//!   it begin after the search's number of epochs).
//! - **too much early feedback**: at the first threshold some L ≥ 0.9 is significantly worse
//!   than L = 0 (Discussion: "too much early feedback leads to a delayed onset of learning",
//!   in all three KUKA conditions).
//! - **the best L changes**: the best L of a row (its most beneficial significant cell, L = 0
//!   where none beats it) is not the same in every reached row (Discussion, "optimal L
//!   trajectory").
//! - **intermediate L best early**: at the second threshold the best L lies in
//!   [`INTERMEDIATE`] (Discussion: intermediate early L for KUKA 4, KUKA 7 and NAO 2 DoF, low
//!   for KUKA 2 DoF, high for NAO 4 DoF).
//!
//! `crate::verdict` numbers them in the paper's order and reads them on the default learner.
//!
//! The complexity band of the Discussion is checked apart ([`BAND_CONCLUSIONS`]), by the
//! `complexity` kind, since it needs each set's complexity curve, which a learning spec does not
//! measure (Discussion, "Task complexity": "the most beneficial choices of early L values are
//! those that lead to a relative task complexity between ≈ 0.78 to ≈ 0.95", and "L values that
//! lead to relatively low task complexities are prone to have a detrimental effect"), at the
//! condition's early threshold (the figure's marks, [`BandEvidence`]):
//!
//! - **best early L in the band**: where some L > 0 beats L = 0 at that threshold, the best
//!   one's relative task complexity lies in the band.
//! - **detrimental L below the band**: where some L is significantly worse than L = 0 at that
//!   threshold, every such L's relative task complexity lies below the band.

use crate::paper::{L_COLUMNS, Level, TABLE3, Table3Row};
use feedfreq_stats::effect_table::{Cell, Row};
use feedfreq_stats::threshold::Threshold;
use std::fmt::Write as _;

/// What one set's runs show, for the checks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Evidence {
    /// The set's effect-table rows in table order: the rate thresholds as the spec lists them
    /// (descending, so the earliest first), then "best".
    pub rows: Vec<Row>,
    /// The late divergence, `None` where the conclusion is read off the table only.
    pub divergence: Option<DivergenceEvidence>,
    /// The relative task complexity of the marked L, `None` outside the `complexity` kind.
    pub band: Option<BandEvidence>,
}

/// One set's figure marks at its early threshold with their relative task complexity.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BandEvidence {
    /// `[low, high]`: the band (the paper's, [`crate::paper::COMPLEXITY_BAND`], by default).
    pub band: [f64; 2],
    /// The best L's relative task complexity, where some L > 0 beats L = 0 at the threshold.
    pub best: Option<f64>,
    /// That of every L significantly worse than L = 0 at the threshold.
    pub detrimental: Vec<f64>,
}

/// Late divergence at L = 0 and at the highest L of one set.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DivergenceEvidence {
    /// Agents at L = 0.
    pub baseline_agents: usize,
    /// Of those, the ones that diverged.
    pub baseline_diverged: usize,
    /// Diverged L = 0 agents whose best lay within the search's horizon.
    pub early_best_then_diverged: usize,
    /// L = 0 agents that learned (not stuck) and how many of them diverged.
    pub baseline_learned: Learned,
    /// The same at the highest L (`None` with one schedule).
    pub highest: Option<Learned>,
}

/// Agents of one group that learned (their best below
/// [`feedfreq_stats::divergence::STUCK_BEST`]), and how many of those diverged.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Learned {
    /// Agents that learned.
    pub agents: usize,
    /// Of those, the ones that diverged.
    pub diverged: usize,
}

impl Learned {
    /// Read off one group's late divergence.
    pub fn of(g: &feedfreq_stats::divergence::GroupDivergence) -> Self {
        Learned {
            agents: g.rise.n - g.stuck,
            diverged: g.learned_diverged,
        }
    }
}

/// One of the paper's conclusions and how to check it.
#[derive(Clone, Copy, Debug)]
pub struct Conclusion {
    /// Short name, the CSV's key.
    pub id: &'static str,
    /// The statement as the Markdown prints it.
    pub statement: &'static str,
    /// The check on one set: `None` where the set's runs cannot tell (a threshold no L
    /// reached, no L ≥ 0.9 in the grid, no divergence at L = 0 for a conclusion about it).
    pub check: fn(&Evidence) -> Option<bool>,
    /// The paper's verdict per paper condition.
    pub paper: Verdict,
    /// The numbers that decide the check on one set, for a reader: the cells or agent counts
    /// it reads.
    pub deciding: fn(&Evidence) -> String,
}

/// Conclusions are one of [`CONCLUSIONS`], told apart by their id.
impl PartialEq for Conclusion {
    fn eq(&self, other: &Self) -> bool {
        self.id == other.id
    }
}

/// Where the paper's verdict comes from.
#[derive(Clone, Copy, Debug)]
pub enum Verdict {
    /// The check run on the paper's Table 3.
    Table3,
    /// Read off the paper's text (per condition; `None`: the paper does not say).
    Text(fn(&str) -> Option<bool>),
}

/// The checks, in the module doc's order.
pub static CONCLUSIONS: [Conclusion; 10] = [
    Conclusion {
        id: "early_benefit",
        statement: "early benefit: some L > 0 better than L = 0 at the first threshold",
        check: early_benefit,
        paper: Verdict::Table3,
        deciding: |e| best_of_row(rate_rows(e).next()),
    },
    Conclusion {
        id: "medium_l_early",
        statement: "medium L early: L = 0.5 better than L = 0 at the second threshold",
        check: medium_l_early,
        paper: Verdict::Table3,
        deciding: |e| cell_of_row(rate_rows(e).nth(1), "0.5"),
    },
    Conclusion {
        id: "late_detriment_high_l",
        statement: "late detriment: some L ≥ 0.9 worse than L = 0 at the last threshold",
        check: late_detriment,
        paper: Verdict::Table3,
        deciding: |e| worst_high_of_row(rate_rows(e).last()),
    },
    Conclusion {
        id: "high_l_long_run",
        statement: "high L not worse in the long run: no L ≥ 0.9 worse in the best row",
        check: high_l_long_run,
        paper: Verdict::Table3,
        deciding: |e| worst_high_of_row(best_row(e)),
    },
    Conclusion {
        id: "baseline_diverges",
        statement: "L = 0 diverges: an agent that learned rises ≥ 10 points after its best",
        check: baseline_diverges,
        // Discussion, first emphasised observation: all conditions but KUKA 4 DoF.
        paper: Verdict::Text(|c| Some(c != "kuka4")),
        deciding: divergence_numbers,
    },
    Conclusion {
        id: "high_l_protects",
        statement: "high L protects: of the agents that learn, a smaller share diverges at the highest L",
        check: high_l_protects,
        // Discussion: KUKA 7, NAO 2 and KUKA 2 DoF; Results, NAO 4 DoFs: its higher L diverge; KUKA 4 DoF
        // has no divergence to protect from.
        paper: Verdict::Text(|c| match c {
            "nao2" | "kuka2" | "kuka7" => Some(true),
            "nao4" => Some(false),
            _ => None,
        }),
        deciding: divergence_numbers,
    },
    Conclusion {
        id: "divergence_after_horizon",
        statement: "divergence after the horizon: no diverged L = 0 agent was best within it",
        check: divergence_after_horizon,
        // Discussion: wherever divergence occurs.
        paper: Verdict::Text(|c| (c != "kuka4").then_some(true)),
        deciding: horizon_numbers,
    },
    Conclusion {
        id: "early_detriment_high_l",
        statement: "too much early feedback: some L ≥ 0.9 worse than L = 0 at the first threshold",
        check: early_detriment,
        // Discussion, "optimal L trajectory": "too much early feedback leads to a delayed onset
        // of learning ... as seen in all 3 KUKA conditions"; the table's first rows say so.
        paper: Verdict::Table3,
        deciding: |e| worst_high_of_row(rate_rows(e).next()),
    },
    Conclusion {
        id: "best_l_changes",
        statement: "the best L changes during training: not the same L best in every row",
        check: best_l_changes,
        // Discussion, "optimal L trajectory": "the best choice of L ... typically changes over
        // time"; read on the table's rows.
        paper: Verdict::Table3,
        deciding: best_per_row,
    },
    Conclusion {
        id: "intermediate_l_early",
        statement: "intermediate L best early: the best L at the second threshold lies in 0.3–0.7",
        check: intermediate_l_early,
        // Discussion: early in training "low L values are optimal for the KUKA 2 DoF condition,
        // intermediate for KUKA 4 DoF, KUKA 7 DoF, and NAO 2 DoF, or high values for the NAO 4
        // DoF" (its own table puts KUKA 7 DoF's best at 0.2 there).
        paper: Verdict::Text(|c| match c {
            "nao2" | "kuka4" | "kuka7" => Some(true),
            "nao4" | "kuka2" => Some(false),
            _ => None,
        }),
        deciding: |e| best_of_row(rate_rows(e).nth(1)),
    },
];

/// The lowest L counted as intermediate (Discussion: 0.2 is "low" for KUKA 2 DoF).
pub const INTERMEDIATE: [f64; 2] = [0.3, 0.7];

fn label_value(c: &Cell) -> Option<f64> {
    c.label.parse::<f64>().ok()
}

/// The row's best L: the most beneficial significant cell, `None` where no L beats L = 0.
fn best_cell(row: &Row) -> Option<&Cell> {
    row.cells
        .as_ref()?
        .iter()
        .filter(|c| beneficial(c))
        .min_by(|a, b| a.effect_pp.total_cmp(&b.effect_pp))
}

fn early_detriment(e: &Evidence) -> Option<bool> {
    high_l_detrimental(rate_rows(e).next()?)
}

/// The best L of every reached row: its label, "0" where no L beats L = 0.
fn best_labels(e: &Evidence) -> Vec<String> {
    e.rows
        .iter()
        .filter(|r| r.cells.is_some())
        .map(|r| best_cell(r).map_or_else(|| "0".to_owned(), |c| c.label.clone()))
        .collect()
}

fn best_l_changes(e: &Evidence) -> Option<bool> {
    let best = best_labels(e);
    (best.len() > 1).then(|| best.iter().any(|b| *b != best[0]))
}

fn intermediate_l_early(e: &Evidence) -> Option<bool> {
    let row = rate_rows(e).nth(1)?;
    row.cells.as_ref()?;
    Some(
        best_cell(row)
            .and_then(label_value)
            .is_some_and(|l| (INTERMEDIATE[0]..=INTERMEDIATE[1]).contains(&l)),
    )
}

fn cell_text(c: &Cell) -> String {
    if c.significant() {
        format!("L = {} {:+.2}{}", c.label, c.effect_pp, c.marker())
    } else {
        format!("L = {} {:+.2} (p = {:.2})", c.label, c.effect_pp, c.p_value)
    }
}

fn row_name(row: &Row) -> String {
    match row.threshold {
        Threshold::Best => "best".to_owned(),
        t => format!("{} %", t.label()),
    }
}

/// `row`'s best L, or that none beats L = 0.
fn best_of_row(row: Option<&Row>) -> String {
    let Some(row) = row else {
        return "no such row".into();
    };
    if row.cells.is_none() {
        return format!("{}: not reached", row_name(row));
    }
    match best_cell(row) {
        Some(c) => format!("{}: best {}", row_name(row), cell_text(c)),
        None => format!("{}: no L better than L = 0", row_name(row)),
    }
}

fn cell_of_row(row: Option<&Row>, label: &str) -> String {
    let Some(row) = row else {
        return "no such row".into();
    };
    match row
        .cells
        .as_ref()
        .and_then(|c| c.iter().find(|c| c.label == label))
    {
        Some(c) => format!("{}: {}", row_name(row), cell_text(c)),
        None => format!("{}: not reached", row_name(row)),
    }
}

/// The worst L ≥ 0.9 of `row` (largest effect).
fn worst_high_of_row(row: Option<&Row>) -> String {
    let Some(row) = row else {
        return "no such row".into();
    };
    let Some(cells) = row.cells.as_ref() else {
        return format!("{}: not reached", row_name(row));
    };
    match cells
        .iter()
        .filter(|c| is_high(c))
        .max_by(|a, b| a.effect_pp.total_cmp(&b.effect_pp))
    {
        Some(c) => format!("{}: worst high {}", row_name(row), cell_text(c)),
        None => format!("{}: no L ≥ 0.9", row_name(row)),
    }
}

fn best_per_row(e: &Evidence) -> String {
    format!("best L per row: {}", best_labels(e).join(", "))
}

fn divergence_numbers(e: &Evidence) -> String {
    let Some(d) = e.divergence else {
        return "no divergence measured".into();
    };
    let stuck = |all: usize, learned: Learned| all - learned.agents;
    let mut s = format!(
        "L = 0: {} of {} learners diverged ({} stuck)",
        d.baseline_learned.diverged,
        d.baseline_learned.agents,
        stuck(d.baseline_agents, d.baseline_learned)
    );
    if let Some(h) = d.highest {
        let _ = write!(s, "; highest L: {} of {} learners", h.diverged, h.agents);
    }
    s
}

fn horizon_numbers(e: &Evidence) -> String {
    let Some(d) = e.divergence else {
        return "no divergence measured".into();
    };
    format!(
        "{} of {} diverged L = 0 agents best within the horizon",
        d.early_best_then_diverged, d.baseline_diverged
    )
}

fn band_numbers(e: &Evidence) -> String {
    let Some(b) = e.band.as_ref() else {
        return "no complexity measured".into();
    };
    let best = b
        .best
        .map_or_else(|| "no L better".to_owned(), |r| format!("best L at {r:.3}"));
    let bad: Vec<String> = b.detrimental.iter().map(|r| format!("{r:.3}")).collect();
    format!(
        "{best}; detrimental at [{}] (band {:.2}–{:.2})",
        bad.join(", "),
        b.band[0],
        b.band[1]
    )
}

fn rate_rows(e: &Evidence) -> impl Iterator<Item = &Row> {
    e.rows
        .iter()
        .filter(|r| matches!(r.threshold, Threshold::Rate(_)))
}

fn best_row(e: &Evidence) -> Option<&Row> {
    e.rows.iter().find(|r| r.threshold == Threshold::Best)
}

fn is_high(c: &Cell) -> bool {
    c.label.parse::<f64>().is_ok_and(|l| l >= 0.9)
}

fn beneficial(c: &Cell) -> bool {
    c.significant() && c.effect_pp < 0.0
}

fn early_benefit(e: &Evidence) -> Option<bool> {
    let cells = rate_rows(e).next()?.cells.as_ref()?;
    Some(cells.iter().any(beneficial))
}

fn medium_l_early(e: &Evidence) -> Option<bool> {
    let cells = rate_rows(e).nth(1)?.cells.as_ref()?;
    cells.iter().find(|c| c.label == "0.5").map(beneficial)
}

/// Whether some L ≥ 0.9 of `row` is significantly worse than L = 0 (`None`: the row was not
/// reached, or the grid has no L ≥ 0.9).
fn high_l_detrimental(row: &Row) -> Option<bool> {
    let cells = row.cells.as_ref()?;
    let mut high = cells.iter().filter(|c| is_high(c)).peekable();
    high.peek()?;
    Some(high.any(Cell::detrimental))
}

fn late_detriment(e: &Evidence) -> Option<bool> {
    high_l_detrimental(rate_rows(e).last()?)
}

fn high_l_long_run(e: &Evidence) -> Option<bool> {
    high_l_detrimental(best_row(e)?).map(|worse| !worse)
}

fn baseline_diverges(e: &Evidence) -> Option<bool> {
    let d = e.divergence?;
    // Divergence "after reaching an initial local optimum": of the agents that learned.
    (d.baseline_learned.agents > 0).then_some(d.baseline_learned.diverged > 0)
}

fn high_l_protects(e: &Evidence) -> Option<bool> {
    let d = e.divergence?;
    let (base, high) = (d.baseline_learned, d.highest?);
    // Nothing to protect from, or no agent at the highest L that learned and could diverge.
    if base.diverged == 0 || high.agents == 0 {
        return None;
    }
    // high.diverged / high.agents < base.diverged / base.agents, in integers.
    Some(high.diverged * base.agents < base.diverged * high.agents)
}

fn divergence_after_horizon(e: &Evidence) -> Option<bool> {
    let d = e.divergence?;
    (d.baseline_diverged > 0).then_some(d.early_best_then_diverged == 0)
}

/// The checks that need a complexity curve, in the module doc's order.
pub static BAND_CONCLUSIONS: [Conclusion; 2] = [
    Conclusion {
        id: "best_early_l_in_band",
        statement: "best early L in the band: the best L's relative task complexity lies in it",
        check: best_early_l_in_band,
        // Discussion, "Task complexity": said of all five conditions (its Fig. 9).
        paper: Verdict::Text(|_| Some(true)),
        deciding: band_numbers,
    },
    Conclusion {
        id: "detrimental_below_band",
        statement: "detrimental L below the band: every L worse than L = 0 at the early threshold lies below it",
        check: detrimental_below_band,
        // Discussion, "Task complexity": "prone to", read as every one.
        paper: Verdict::Text(|_| Some(true)),
        deciding: band_numbers,
    },
];

fn best_early_l_in_band(e: &Evidence) -> Option<bool> {
    let b = e.band.as_ref()?;
    b.best.map(|r| b.band[0] <= r && r <= b.band[1])
}

fn detrimental_below_band(e: &Evidence) -> Option<bool> {
    let b = e.band.as_ref()?;
    (!b.detrimental.is_empty()).then(|| b.detrimental.iter().all(|r| *r < b.band[0]))
}

/// The paper's Table 3 rows of `condition` as our effect-table rows: a printed cell is
/// significant at its marker's level (p taken as just below it), "-" is not significant.
pub fn paper_evidence(condition: &str) -> Evidence {
    let as_row = |r: &Table3Row| Row {
        condition: r.condition.into(),
        threshold: match r.threshold_pct {
            Some(pct) => Threshold::Rate(pct / 100.0),
            None => Threshold::Best,
        },
        reference_steps: None,
        cells: Some(
            r.cells
                .iter()
                .zip(L_COLUMNS)
                .map(|(cell, label)| Cell {
                    label: label.into(),
                    effect_pp: cell.map_or(0.0, |c| c.effect_pp),
                    p_value: match cell.map(|c| c.level) {
                        None => 1.0,
                        Some(Level::Significant) => 0.01,
                        Some(Level::Highly) => 1e-4,
                    },
                })
                .collect(),
        ),
    };
    Evidence {
        rows: TABLE3
            .iter()
            .filter(|r| r.condition == condition)
            .map(as_row)
            .collect(),
        divergence: None,
        band: None,
    }
}

/// The paper's verdict on `conclusion` for the paper condition `condition`.
pub fn paper_verdict(conclusion: &Conclusion, condition: &str) -> Option<bool> {
    match conclusion.paper {
        Verdict::Table3 => (conclusion.check)(&paper_evidence(condition)),
        Verdict::Text(f) => f(condition),
    }
}

/// One conclusion across the sets of one condition.
#[derive(Clone, Debug, PartialEq)]
pub struct AcrossSets {
    /// The condition the sets are of.
    pub condition: String,
    /// The paper's conclusion checked.
    pub conclusion: &'static Conclusion,
    /// Whether it holds in the paper's own results (`None`: they cannot tell).
    pub paper: Option<bool>,
    /// The verdict of each set, in the order the sets were given (`None`: its runs cannot
    /// tell).
    pub per_set: Vec<Option<bool>>,
}

/// How widely a conclusion holds across sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reach {
    /// More than half of the sets that can tell.
    Most,
    /// At least one, at most half.
    Some,
    /// None of them.
    None,
    /// No set can tell.
    Untested,
}

impl Reach {
    /// `most`, `some`, `none` or `untested`, as the tables write it.
    pub fn name(self) -> &'static str {
        match self {
            Reach::Most => "most",
            Reach::Some => "some",
            Reach::None => "none",
            Reach::Untested => "untested",
        }
    }
}

impl AcrossSets {
    /// Sets where it holds.
    pub fn holds(&self) -> usize {
        self.per_set.iter().filter(|v| **v == Some(true)).count()
    }

    /// Sets whose runs can tell.
    pub fn measurable(&self) -> usize {
        self.per_set.iter().filter(|v| v.is_some()).count()
    }

    /// Sets in all.
    pub fn sets(&self) -> usize {
        self.per_set.len()
    }

    /// How widely the conclusion holds across the sets that can tell.
    pub fn reach(&self) -> Reach {
        match (self.holds(), self.measurable()) {
            (_, 0) => Reach::Untested,
            (0, _) => Reach::None,
            (h, m) if 2 * h > m => Reach::Most,
            _ => Reach::Some,
        }
    }
}

/// Every conclusion over the sets of `condition` (a paper condition, or a variant that
/// [`feedfreq_kinematics::paper_condition`] maps to one), each set's [`Evidence`] given.
pub fn across_sets(condition: &str, sets: &[Evidence]) -> Vec<AcrossSets> {
    across_sets_of(&CONCLUSIONS, condition, sets)
}

/// [`across_sets`] for the conclusions `of` ([`CONCLUSIONS`] or [`BAND_CONCLUSIONS`]).
pub fn across_sets_of(
    of: &'static [Conclusion],
    condition: &str,
    sets: &[Evidence],
) -> Vec<AcrossSets> {
    let paper_condition = feedfreq_kinematics::paper_condition(condition).unwrap_or(condition);
    of.iter()
        .map(|c| {
            let verdicts: Vec<Option<bool>> = sets.iter().map(|e| (c.check)(e)).collect();
            AcrossSets {
                condition: condition.to_owned(),
                conclusion: c,
                paper: paper_verdict(c, paper_condition),
                per_set: verdicts,
            }
        })
        .collect()
}

/// "yes", "no", or `unknown` where the paper does not say.
fn yes_no(v: Option<bool>, unknown: &'static str) -> &'static str {
    match v {
        Some(true) => "yes",
        Some(false) => "no",
        None => unknown,
    }
}

/// Markdown: one row per condition and conclusion.
pub fn to_markdown(rows: &[AcrossSets]) -> String {
    let mut s = String::from(
        "The paper's conclusions across hyperparameter sets (crates/report/src/conclusions.rs \
         defines each check; \"paper\" is the same check on Table 3, or the paper's text where \
         the table cannot tell). \"Holds in\": sets where it holds of the sets whose runs \
         can tell; most = more than half of them.\n\n\
         | condition | conclusion | paper | holds in | of sets | reach |\n|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} / {} | {} | {} |",
            r.condition,
            r.conclusion.statement,
            yes_no(r.paper, "—"),
            r.holds(),
            r.measurable(),
            r.sets(),
            r.reach().name()
        );
    }
    s
}

/// CSV: `condition,conclusion,paper,holds,measurable,sets,reach`.
pub fn to_csv(rows: &[AcrossSets]) -> String {
    let mut s = String::from("condition,conclusion,paper,holds,measurable,sets,reach\n");
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{}",
            r.condition,
            r.conclusion.id,
            yes_no(r.paper, ""),
            r.holds(),
            r.measurable(),
            r.sets(),
            r.reach().name()
        );
    }
    s
}

/// How often each set's verdict is the paper's: for the rows of one condition (all with the
/// same number of sets), per set `(same as the paper, conclusions both can tell)`.
pub fn as_the_paper(rows: &[AcrossSets]) -> Vec<(usize, usize)> {
    let mut counts = vec![(0, 0); rows.first().map_or(0, AcrossSets::sets)];
    for r in rows {
        let Some(paper) = r.paper else { continue };
        for (count, v) in counts.iter_mut().zip(&r.per_set) {
            if let Some(v) = v {
                count.1 += 1;
                count.0 += usize::from(*v == paper);
            }
        }
    }
    counts
}

/// Markdown: per condition one row per conclusion and one column per set, each cell that
/// set's verdict, and a last row counting the verdicts that are the paper's
/// ([`as_the_paper`]); `labels` gives a condition's set labels in the order of
/// [`AcrossSets::per_set`]. For a spec whose sets are readings of the learner, this is which
/// of the paper's conclusions hold under which reading.
pub fn verdicts_to_markdown(rows: &[AcrossSets], labels: impl Fn(&str) -> Vec<String>) -> String {
    let mut s = String::from(
        "The paper's conclusions, set by set (crates/report/src/conclusions.rs defines each \
         check; \"paper\" is the same check on Table 3, or the paper's text where the table \
         cannot tell; \"?\": the set's runs cannot tell; \"as the paper\": verdicts that are \
         the paper's, of the conclusions both can tell).\n",
    );
    for group in rows.chunk_by(|a, b| a.condition == b.condition) {
        let condition = &group[0].condition;
        let names = labels(condition);
        let _ = write!(s, "\n| {condition}: conclusion | paper |");
        for n in &names {
            let _ = write!(s, " {n} |");
        }
        s.push_str("\n|---|---|");
        s.push_str(&"---|".repeat(names.len()));
        s.push('\n');
        for r in group {
            let _ = write!(
                s,
                "| {} | {} |",
                r.conclusion.statement,
                yes_no(r.paper, "—")
            );
            for v in &r.per_set {
                let _ = write!(s, " {} |", yes_no(*v, "?"));
            }
            s.push('\n');
        }
        s.push_str("| as the paper | — |");
        for (same, of) in as_the_paper(group) {
            let _ = write!(s, " {same} / {of} |");
        }
        s.push('\n');
    }
    s
}

/// CSV, one row per condition, set and conclusion: `condition,set,conclusion,paper,verdict`
/// (`verdict` empty where the set's runs cannot tell).
pub fn verdicts_to_csv(rows: &[AcrossSets], labels: impl Fn(&str) -> Vec<String>) -> String {
    let mut s = String::from("condition,set,conclusion,paper,verdict\n");
    for r in rows {
        for (set, v) in labels(&r.condition).iter().zip(&r.per_set) {
            let _ = writeln!(
                s,
                "{},{},{},{},{}",
                r.condition,
                set,
                r.conclusion.id,
                yes_no(r.paper, ""),
                yes_no(*v, "")
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn verdicts(condition: &str) -> Vec<Option<bool>> {
        CONCLUSIONS
            .iter()
            .map(|c| paper_verdict(c, condition))
            .collect()
    }

    #[test]
    fn as_the_paper_counts_only_conclusions_both_sides_can_tell() {
        let row = |paper: Option<bool>, per_set: Vec<Option<bool>>| AcrossSets {
            condition: "nao2".into(),
            conclusion: &CONCLUSIONS[0],
            paper,
            per_set,
        };
        let rows = [
            row(Some(true), vec![Some(true), Some(false), None]),
            row(Some(false), vec![Some(false), Some(false), Some(true)]),
            // The paper cannot tell: no set's verdict counts.
            row(None, vec![Some(true), Some(true), Some(true)]),
        ];
        assert_eq!(as_the_paper(&rows), [(2, 2), (1, 2), (0, 1)]);
        assert!(as_the_paper(&[]).is_empty());
    }

    #[test]
    fn the_checks_on_table3_give_the_papers_own_reading() {
        // Early benefit everywhere but KUKA 2 DoF (Discussion): the checks on the paper's table agree.
        for c in ["nao2", "nao4", "kuka4", "kuka7"] {
            assert_eq!(verdicts(c)[0], Some(true), "{c}");
        }
        assert_eq!(verdicts("kuka2")[0], Some(false));
        // High L not worse in the long run everywhere but NAO 4 DoF (Discussion) — and KUKA 4 DoF, whose
        // best row marks L = 0.99 detrimental (+2.11◆) although the text does not say so.
        let long_run: Vec<_> = ["nao2", "nao4", "kuka2", "kuka4", "kuka7"]
            .iter()
            .map(|c| verdicts(c)[3])
            .collect();
        assert_eq!(
            long_run,
            [Some(true), Some(false), Some(true), Some(false), Some(true)]
        );
        // L = 0.5 at the second threshold: KUKA 2 DoF's 40 % row prints "-" there.
        assert_eq!(verdicts("kuka2")[1], Some(false));
        assert_eq!(verdicts("nao2")[1], Some(true));
        // The last threshold: only NAO 2 DoF has no detrimental L ≥ 0.9.
        assert_eq!(verdicts("nao2")[2], Some(false));
        assert_eq!(verdicts("nao4")[2], Some(true));
        // Divergence from the text.
        assert_eq!(verdicts("kuka4")[4], Some(false));
        assert_eq!(verdicts("kuka4")[5], None);
        assert_eq!(verdicts("nao4")[5], Some(false));
    }

    fn cell(label: &str, effect_pp: f64, p_value: f64) -> Cell {
        Cell {
            label: label.into(),
            effect_pp,
            p_value,
        }
    }

    fn row(threshold: Threshold, cells: Option<Vec<Cell>>) -> Row {
        Row {
            condition: "nao2@t1".into(),
            threshold,
            reference_steps: None,
            cells,
        }
    }

    /// Every agent learned.
    fn diverging(base: (usize, usize), early: usize, high: (usize, usize)) -> Evidence {
        learning(base, base, early, high)
    }

    /// `base`: L = 0 agents and diverged ones; `learned`, `high`: agents that learned and
    /// diverged ones, at L = 0 and at the highest L.
    fn learning(
        base: (usize, usize),
        learned: (usize, usize),
        early: usize,
        high: (usize, usize),
    ) -> Evidence {
        let l = |(agents, diverged)| Learned { agents, diverged };
        Evidence {
            rows: Vec::new(),
            divergence: Some(DivergenceEvidence {
                baseline_agents: base.0,
                baseline_diverged: base.1,
                early_best_then_diverged: early,
                baseline_learned: l(learned),
                highest: Some(l(high)),
            }),
            band: None,
        }
    }

    #[test]
    fn divergence_checks_compare_shares_and_need_divergence_at_l0() {
        let protects = |e: &Evidence| high_l_protects(e);
        assert_eq!(protects(&diverging((20, 4), 0, (20, 1))), Some(true));
        assert_eq!(protects(&diverging((20, 4), 0, (20, 4))), Some(false));
        // Shares, not counts: 2 of 5 against 4 of 20.
        assert_eq!(protects(&diverging((5, 2), 0, (20, 4))), Some(true));
        assert_eq!(protects(&diverging((20, 0), 0, (20, 3))), None);
        // Stuck agents are left out: none of the highest L's learned, so it cannot tell.
        assert_eq!(protects(&learning((20, 4), (20, 4), 0, (0, 0))), None);
        // 1 of 4 learners against 4 of 20 is a larger share, though fewer of all 20 agents.
        assert_eq!(
            protects(&learning((20, 4), (20, 4), 0, (4, 1))),
            Some(false)
        );
        // The L = 0 divergence was all among stuck agents: nothing to protect from.
        assert_eq!(protects(&learning((20, 3), (15, 0), 0, (20, 0))), None);
        assert_eq!(
            baseline_diverges(&diverging((20, 0), 0, (20, 3))),
            Some(false)
        );
        assert_eq!(
            divergence_after_horizon(&diverging((20, 3), 1, (20, 0))),
            Some(false)
        );
        assert_eq!(
            divergence_after_horizon(&diverging((20, 3), 0, (20, 0))),
            Some(true)
        );
        assert_eq!(
            divergence_after_horizon(&diverging((20, 0), 0, (20, 0))),
            None
        );
    }

    #[test]
    fn table_checks_read_the_right_rows_and_say_when_they_cannot_tell() {
        let e = Evidence {
            rows: vec![
                row(
                    Threshold::Rate(0.1),
                    Some(vec![cell("0.5", -3.0, 0.2), cell("0.99", 5.0, 0.3)]),
                ),
                row(
                    Threshold::Rate(0.05),
                    Some(vec![cell("0.5", -3.0, 0.01), cell("0.99", 5.0, 0.3)]),
                ),
                row(Threshold::Rate(0.02), None),
                row(
                    Threshold::Best,
                    Some(vec![cell("0.5", -1.0, 0.01), cell("0.99", 2.0, 0.001)]),
                ),
            ],
            divergence: None,
            band: None,
        };
        assert_eq!(early_benefit(&e), Some(false));
        assert_eq!(medium_l_early(&e), Some(true));
        // No L reached the last threshold.
        assert_eq!(late_detriment(&e), None);
        assert_eq!(high_l_long_run(&e), Some(false));
        assert_eq!(baseline_diverges(&e), None);
        let across = across_sets("nao2", &[e.clone(), e]);
        assert_eq!(across[1].holds(), 2);
        assert_eq!(across[1].reach(), Reach::Most);
        assert_eq!(across[2].reach(), Reach::Untested);
        assert_eq!(across[0].reach(), Reach::None);
        assert_eq!(across[0].paper, Some(true));
    }

    #[test]
    fn reach_is_a_share_of_the_sets_that_can_tell() {
        // `holds` sets where it holds, `measurable - holds` where it does not, and the rest of
        // ten sets unable to tell.
        let a = |holds: usize, measurable: usize| AcrossSets {
            condition: "nao2".into(),
            conclusion: &CONCLUSIONS[0],
            paper: None,
            per_set: [
                vec![Some(true); holds],
                vec![Some(false); measurable - holds],
                vec![None; 10 - measurable],
            ]
            .concat(),
        };
        assert_eq!(a(3, 5).reach(), Reach::Most);
        assert_eq!(a(2, 4).reach(), Reach::Some);
        assert_eq!(a(0, 4).reach(), Reach::None);
        assert_eq!(a(0, 0).reach(), Reach::Untested);
    }

    #[test]
    fn band_checks_read_the_marks_complexity_and_say_when_they_cannot_tell() {
        let e = |best: Option<f64>, detrimental: &[f64]| Evidence {
            band: Some(BandEvidence {
                band: crate::paper::COMPLEXITY_BAND,
                best,
                detrimental: detrimental.to_vec(),
            }),
            ..Evidence::default()
        };
        let checks = |e: &Evidence| -> Vec<Option<bool>> {
            BAND_CONCLUSIONS.iter().map(|c| (c.check)(e)).collect()
        };
        // Inside the band, edges included; every detrimental L below it.
        assert_eq!(
            checks(&e(Some(0.848), &[0.69, 0.558])),
            [Some(true), Some(true)]
        );
        assert_eq!(checks(&e(Some(0.78), &[0.7799])), [Some(true), Some(true)]);
        assert_eq!(checks(&e(Some(0.95), &[])), [Some(true), None]);
        // Best L below the band (as nao4's 0.9 at 0.718, fig-complexity-band.md), and one
        // detrimental L inside it (nao4 has none).
        assert_eq!(
            checks(&e(Some(0.718), &[0.5, 0.8])),
            [Some(false), Some(false)]
        );
        assert_eq!(checks(&e(Some(0.951), &[])), [Some(false), None]);
        // No L beats L = 0, none is detrimental: nothing to tell.
        assert_eq!(checks(&e(None, &[])), [None, None]);
        // Outside the complexity kind there is no band evidence.
        assert_eq!(checks(&Evidence::default()), [None, None]);
        // Across sets: counted as the other conclusions, with the paper's word for every task.
        let sets = [e(Some(0.85), &[0.5]), e(Some(0.6), &[0.9]), e(None, &[])];
        let across = across_sets_of(&BAND_CONCLUSIONS, "nao2", &sets);
        let counts: Vec<(usize, usize, usize, Option<bool>)> = across
            .iter()
            .map(|a| (a.holds(), a.measurable(), a.sets(), a.paper))
            .collect();
        assert_eq!(counts, [(1, 2, 3, Some(true)), (1, 2, 3, Some(true))]);
        assert_eq!(across[0].reach(), Reach::Some);
    }
}
