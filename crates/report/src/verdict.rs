//! The study's verdict: does the paper reproduce? Each of the paper's conclusions, numbered in
//! the order its Results and Discussion state them ([`ITEMS`]), checked per condition on the
//! default learner's runs (Table 3's grid) against the paper's own verdict, with the numbers
//! that decide it and how many other readings of the learner and other hyperparameter sets
//! give the paper's verdict; Table 3's cell-by-cell agreement; and the answers to the
//! questions the paper leaves open (statistics, advice quality, budgets, automatic L,
//! capacity, the initial-L heuristic across tasks), one line each. [`Study::to_markdown`] is
//! `docs/RESULTS.md` (`cargo xtask docs`); [`verdict_lines`] ends `cargo xtask reproduce
//! table3`.
//!
//! Every number comes from the typed analysis results it is given; nothing is typed here but
//! the paper's statements and where they stand.

use crate::analysis::{AgainstBest, ComplexityTable, EffectAnalysis, ScheduleComparison};
use crate::conclusions::{
    AcrossSets, BAND_CONCLUSIONS, CONCLUSIONS, Conclusion, Evidence, paper_verdict,
};
use crate::paper::PaperComparison;
use crate::table_order::first_appearance;
use crate::tasks::TasksAnalysis;
use std::fmt::Write as _;

/// The paper's five conditions, in Table 3's order.
pub const PAPER_CONDITIONS: [&str; 5] = ["nao2", "nao4", "kuka2", "kuka4", "kuka7"];

/// One numbered conclusion: which check reads it and where the paper states it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Item {
    /// The check's id ([`CONCLUSIONS`], [`BAND_CONCLUSIONS`], or [`ADAPTIVE`]).
    pub id: &'static str,
    /// Where the paper states it.
    pub section: &'static str,
}

/// The adaptive schedule's check (Discussion, Fig. 8), read from a schedules spec.
pub const ADAPTIVE: &str = "adaptive_wins";

/// The conclusions in the order the paper states them; `C<n>` is the n-th.
pub const ITEMS: [Item; 13] = [
    Item {
        id: "baseline_diverges",
        section: "Discussion 1, policy robustness",
    },
    Item {
        id: "high_l_protects",
        section: "Discussion 1, policy robustness",
    },
    Item {
        id: "divergence_after_horizon",
        section: "Discussion 1, policy robustness",
    },
    Item {
        id: "high_l_long_run",
        section: "Discussion 2, optimal long-term L",
    },
    Item {
        id: "late_detriment_high_l",
        section: "Results, NAO 4 DoF; Discussion 2",
    },
    Item {
        id: "best_l_changes",
        section: "Discussion 3, optimal L trajectory",
    },
    Item {
        id: "early_benefit",
        section: "Discussion 3, first finding",
    },
    Item {
        id: "intermediate_l_early",
        section: "Discussion 3, second finding; early L",
    },
    Item {
        id: "medium_l_early",
        section: "Discussion, task complexity (second threshold)",
    },
    Item {
        id: "early_detriment_high_l",
        section: "Discussion 3, third finding",
    },
    Item {
        id: ADAPTIVE,
        section: "Discussion, adaptive schedule (Fig. 8)",
    },
    Item {
        id: "best_early_l_in_band",
        section: "Discussion, task complexity",
    },
    Item {
        id: "detrimental_below_band",
        section: "Discussion, task complexity",
    },
];

/// The statement of the adaptive check.
const ADAPTIVE_STATEMENT: &str =
    "the adaptive schedule wins: its area under the curve is below every fixed L's";

/// The number `C<n>` of the check `id`.
pub fn number(id: &str) -> Option<usize> {
    ITEMS.iter().position(|i| i.id == id).map(|i| i + 1)
}

fn conclusion(id: &str) -> Option<&'static Conclusion> {
    CONCLUSIONS
        .iter()
        .chain(&BAND_CONCLUSIONS)
        .find(|c| c.id == id)
}

/// How our verdict stands to the paper's in one condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standing {
    /// Ours is the paper's.
    Holds,
    /// Ours is the other.
    DoesNot,
    /// Our runs cannot tell.
    CannotTell,
    /// The paper does not say; ours is given.
    PaperSilent(bool),
}

impl Standing {
    /// Our verdict against the paper's.
    pub fn of(ours: Option<bool>, paper: Option<bool>) -> Standing {
        match (ours, paper) {
            (None, _) => Standing::CannotTell,
            (Some(o), None) => Standing::PaperSilent(o),
            (Some(o), Some(p)) if o == p => Standing::Holds,
            (Some(_), Some(_)) => Standing::DoesNot,
        }
    }

    /// As the document prints it.
    pub fn name(self) -> &'static str {
        match self {
            Standing::Holds => "holds",
            Standing::DoesNot => "does not",
            Standing::CannotTell => "?",
            Standing::PaperSilent(true) => "(yes)",
            Standing::PaperSilent(false) => "(no)",
        }
    }
}

/// Over the conditions where both sides can tell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Overall {
    /// In every condition both sides tell.
    Holds,
    /// In some of them.
    Partly,
    /// In none of them.
    DoesNot,
    /// No condition where both sides tell.
    Untested,
}

impl Overall {
    /// As the document and the terminal print it.
    pub fn name(self) -> &'static str {
        match self {
            Overall::Holds => "holds",
            Overall::Partly => "partly",
            Overall::DoesNot => "does not hold",
            Overall::Untested => "untested",
        }
    }
}

/// One conclusion in one condition.
#[derive(Clone, Debug, PartialEq)]
pub struct ConditionVerdict {
    /// The condition (or variant) checked.
    pub condition: String,
    /// Our verdict (`None`: our runs cannot tell).
    pub ours: Option<bool>,
    /// The paper's (`None`: it does not say).
    pub paper: Option<bool>,
    /// The numbers the check read.
    pub deciding: String,
}

impl ConditionVerdict {
    /// How ours stands to the paper's.
    pub fn standing(&self) -> Standing {
        Standing::of(self.ours, self.paper)
    }
}

/// Verdicts of other learners (readings or sets): `(same as the paper, can tell)`.
pub type Agreeing = (usize, usize);

/// One numbered conclusion across the conditions.
#[derive(Clone, Debug, PartialEq)]
pub struct ItemVerdict {
    /// `n` of `C<n>`.
    pub number: usize,
    /// Which check and where the paper states it.
    pub item: Item,
    /// The check's statement.
    pub statement: &'static str,
    /// One verdict per condition measured.
    pub conditions: Vec<ConditionVerdict>,
    /// Over every condition: readings of the learner giving the paper's verdict.
    pub readings: Option<Agreeing>,
    /// Over every condition: hyperparameter sets giving the paper's verdict.
    pub sets: Option<Agreeing>,
}

impl ItemVerdict {
    /// Across the conditions where both sides tell.
    pub fn overall(&self) -> Overall {
        let told: Vec<Standing> = self
            .conditions
            .iter()
            .map(ConditionVerdict::standing)
            .filter(|s| matches!(s, Standing::Holds | Standing::DoesNot))
            .collect();
        let holds = told.iter().filter(|s| **s == Standing::Holds).count();
        match (holds, told.len()) {
            (_, 0) => Overall::Untested,
            (h, n) if h == n => Overall::Holds,
            (0, _) => Overall::DoesNot,
            _ => Overall::Partly,
        }
    }

    fn in_conditions(&self, s: Standing) -> Vec<&str> {
        self.conditions
            .iter()
            .filter(|c| c.standing() == s)
            .map(|c| c.condition.as_str())
            .collect()
    }

    /// One terminal line: `conclusion C3 (statement): does not hold (holds in …; not in …)`.
    pub fn line(&self) -> String {
        let mut parts = Vec::new();
        for (s, name) in [
            (Standing::Holds, "holds in"),
            (Standing::DoesNot, "not in"),
            (Standing::CannotTell, "cannot tell in"),
        ] {
            let cs = self.in_conditions(s);
            if !cs.is_empty() {
                parts.push(format!("{name} {}", cs.join(", ")));
            }
        }
        let silent: Vec<String> = self
            .conditions
            .iter()
            .filter_map(|c| match c.standing() {
                Standing::PaperSilent(v) => {
                    Some(format!("{} {}", c.condition, if v { "yes" } else { "no" }))
                }
                _ => None,
            })
            .collect();
        if !silent.is_empty() {
            parts.push(format!("paper silent, ours: {}", silent.join(", ")));
        }
        format!(
            "conclusion C{} ({}): {} ({})",
            self.number,
            self.statement,
            self.overall().name(),
            parts.join("; ")
        )
    }
}

/// Each conclusion of [`CONCLUSIONS`] on the default learner's evidence per condition (an
/// effect-table analysis' [`EffectAnalysis::evidence`]), numbered as [`ITEMS`], in that order.
pub fn default_verdicts(evidence: &[(String, Evidence)]) -> Vec<ItemVerdict> {
    ITEMS
        .iter()
        .enumerate()
        .filter_map(|(i, item)| {
            let c = CONCLUSIONS.iter().find(|c| c.id == item.id)?;
            Some(ItemVerdict {
                number: i + 1,
                item: *item,
                statement: c.statement,
                conditions: evidence
                    .iter()
                    .map(|(condition, e)| condition_verdict(c, condition, e))
                    .collect(),
                readings: None,
                sets: None,
            })
        })
        .collect()
}

fn condition_verdict(c: &Conclusion, condition: &str, e: &Evidence) -> ConditionVerdict {
    let paper_condition = feedfreq_kinematics::paper_condition(condition).unwrap_or(condition);
    ConditionVerdict {
        condition: condition.to_owned(),
        ours: (c.check)(e),
        paper: paper_verdict(c, paper_condition),
        deciding: (c.deciding)(e),
    }
}

/// `cargo xtask reproduce`'s closing lines: one per conclusion its effect table can decide.
pub fn verdict_lines(analysis: &EffectAnalysis) -> Vec<String> {
    default_verdicts(&analysis.evidence)
        .iter()
        .map(ItemVerdict::line)
        .collect()
}

/// Over `across` (a sets analysis' conclusions): per conclusion id, the sets of every
/// condition giving the paper's verdict (where the paper is silent: those where it holds), of
/// those that can tell.
pub fn agreeing(across: &[AcrossSets]) -> Vec<(&'static str, Agreeing)> {
    let mut out: Vec<(&'static str, Agreeing)> = Vec::new();
    for a in across {
        let id = a.conclusion.id;
        if !out.iter().any(|(i, _)| *i == id) {
            out.push((id, (0, 0)));
        }
        let entry = &mut out.iter_mut().find(|(i, _)| *i == id).expect("pushed").1;
        for v in a.per_set.iter().flatten() {
            entry.1 += 1;
            entry.0 += usize::from(*v == a.paper.unwrap_or(true));
        }
    }
    out
}

/// What the study's results document reads: the analyses of the specs it summarises, each
/// `None` where it was not given.
#[derive(Debug, Default)]
pub struct Study<'a> {
    /// `table3`: the default learner on the paper's grid.
    pub table3: Option<&'a EffectAnalysis>,
    /// `fidelity-readings`: the conclusions under each reading of the learner.
    pub readings: Option<&'a EffectAnalysis>,
    /// `sets-conclusions`: the conclusions under other hyperparameter sets.
    pub sets: Option<&'a EffectAnalysis>,
    /// `fig-adaptive`.
    pub adaptive: Option<&'a ScheduleComparison>,
    /// `fig-complexity`.
    pub complexity: Option<&'a ComplexityTable>,
    /// `sets-complexity`: the band checks across sets.
    pub complexity_sets: Option<&'a ComplexityTable>,
    /// `fig-advice-quality`.
    pub advice: Option<&'a EffectAnalysis>,
    /// `fig-budget`.
    pub budgets: Option<&'a EffectAnalysis>,
    /// `fig-auto-l`.
    pub auto_l: Option<&'a ScheduleComparison>,
    /// `fig-capacity`.
    pub capacity: Option<&'a EffectAnalysis>,
    /// `fig-tasks`: the paper's heuristic across the paper's tasks and the task family.
    pub tasks: Option<&'a TasksAnalysis>,
}

fn sets_agreeing(a: Option<&EffectAnalysis>) -> Vec<(&'static str, Agreeing)> {
    a.and_then(|a| a.sets.as_ref())
        .and_then(|s| s.conclusions.as_deref())
        .map(agreeing)
        .unwrap_or_default()
}

fn lookup(v: &[(&'static str, Agreeing)], id: &str) -> Option<Agreeing> {
    v.iter().find(|(i, _)| *i == id).map(|(_, a)| *a)
}

/// The adaptive check per condition of a schedules comparison: whether the named schedule's
/// area lies below every fixed L's.
fn adaptive_verdicts(cmp: &ScheduleComparison) -> Vec<ConditionVerdict> {
    let conditions = first_appearance(cmp.areas.iter().map(|r| r.condition.as_str()));
    conditions
        .into_iter()
        .filter_map(|condition| {
            let rows: Vec<_> = cmp
                .areas
                .iter()
                .filter(|r| r.condition == condition)
                .collect();
            let fixed = rows
                .iter()
                .filter(|r| {
                    matches!(
                        r.schedule,
                        feedfreq_bench_harness::grid::ScheduleKey::Fixed(_)
                    )
                })
                .min_by(|a, b| a.area.total_cmp(&b.area))?;
            let named = rows.iter().find(|r| {
                matches!(
                    r.schedule,
                    feedfreq_bench_harness::grid::ScheduleKey::Named(_)
                )
            })?;
            let paper_condition =
                feedfreq_kinematics::paper_condition(condition).unwrap_or(condition);
            Some(ConditionVerdict {
                condition: condition.to_owned(),
                ours: Some(named.area < fixed.area),
                // The paper ran it on KUKA 2 DoF only: "the adaptive strategy is superior".
                paper: (paper_condition == "kuka2").then_some(true),
                deciding: format!(
                    "area {}: {:.0}, best fixed L = {}: {:.0}",
                    named.schedule, named.area, fixed.schedule, fixed.area
                ),
            })
        })
        .collect()
}

/// The band checks per marked condition of a complexity table.
fn band_verdicts(c: &Conclusion, table: &ComplexityTable) -> Vec<ConditionVerdict> {
    table
        .band_rows
        .iter()
        .map(|r| {
            let e = Evidence {
                band: Some(r.evidence.clone()),
                ..Evidence::default()
            };
            condition_verdict(c, &r.condition, &e)
        })
        .collect()
}

impl Study<'_> {
    /// Every numbered conclusion this study's analyses can read, in [`ITEMS`]' order.
    pub fn items(&self) -> Vec<ItemVerdict> {
        let readings = sets_agreeing(self.readings);
        let sets = sets_agreeing(self.sets);
        let band_sets = self
            .complexity_sets
            .map(|t| agreeing(&t.across))
            .unwrap_or_default();
        let mut out = Vec::new();
        for (i, item) in ITEMS.iter().enumerate() {
            let (statement, conditions) = if item.id == ADAPTIVE {
                (
                    ADAPTIVE_STATEMENT,
                    self.adaptive.map(adaptive_verdicts).unwrap_or_default(),
                )
            } else if let Some(c) = BAND_CONCLUSIONS.iter().find(|c| c.id == item.id) {
                (
                    c.statement,
                    self.complexity
                        .map(|t| band_verdicts(c, t))
                        .unwrap_or_default(),
                )
            } else {
                let c = conclusion(item.id).expect("every item is a check");
                let evidence = self.table3.map(|a| a.evidence.as_slice()).unwrap_or(&[]);
                (
                    c.statement,
                    evidence
                        .iter()
                        .map(|(condition, e)| condition_verdict(c, condition, e))
                        .collect(),
                )
            };
            let is_band = BAND_CONCLUSIONS.iter().any(|c| c.id == item.id);
            out.push(ItemVerdict {
                number: i + 1,
                item: *item,
                statement,
                conditions,
                readings: lookup(&readings, item.id),
                sets: if is_band {
                    lookup(&band_sets, item.id)
                } else {
                    lookup(&sets, item.id)
                },
            });
        }
        out
    }

    /// `docs/RESULTS.md`.
    pub fn to_markdown(&self) -> String {
        let mut s = String::from(
            "# Results: what reproduces\n\n\
             Generated by `cargo xtask docs` from the run archive (`archive/`); `cargo xtask docs \
             --check` (CI) fails where this file differs from what the code computes, so nothing \
             here is typed by hand. The checks are `crates/report/src/conclusions.rs`, this page \
             `crates/report/src/verdict.rs`.\n\n",
        );
        let comparison = self.table3.and_then(|a| a.comparison.as_ref());
        if let Some(cmp) = comparison {
            let (agree, total) = cmp.total();
            let c = cmp.total_counts();
            let _ = writeln!(
                s,
                "**Table 3: {agree} of {total} cells agree** with the paper (both significant with \
                 the same sign: {}; neither significant: {}); only the paper's significant: {}; \
                 only ours: {}; opposite signs: {}; threshold not reached: {}.\n",
                c[0], c[1], c[2], c[3], c[4], c[5]
            );
        }
        let items = self.items();
        let count = |o: Overall| items.iter().filter(|i| i.overall() == o).count();
        let _ = writeln!(
            s,
            "**The paper's {} conclusions: holds {}, partly {}, does not hold {}, untested {}** — per condition, our check on the default learner against the paper's \
             verdict (the same check on its Table 3, or its text where the table cannot tell).\n",
            items.len(),
            count(Overall::Holds),
            count(Overall::Partly),
            count(Overall::DoesNot),
            count(Overall::Untested)
        );
        s.push_str("| | conclusion | verdict |");
        for c in PAPER_CONDITIONS {
            let _ = write!(s, " {c} |");
        }
        s.push_str(" other readings | other sets |\n|---|---|---|");
        s.push_str(&"---|".repeat(PAPER_CONDITIONS.len() + 2));
        s.push('\n');
        let agreeing_text =
            |a: Option<Agreeing>| a.map_or("—".to_owned(), |(x, n)| format!("{x} / {n}"));
        for it in &items {
            let _ = write!(
                s,
                "| C{} | {} | {} |",
                it.number,
                it.statement,
                it.overall().name()
            );
            for c in PAPER_CONDITIONS {
                let cell = it
                    .conditions
                    .iter()
                    .find(|v| v.condition == c)
                    .map_or("—", |v| v.standing().name());
                let _ = write!(s, " {cell} |");
            }
            let _ = writeln!(
                s,
                " {} | {} |",
                agreeing_text(it.readings),
                agreeing_text(it.sets)
            );
        }
        s.push_str(
            "\nholds: our verdict is the paper's (also where the paper finds an exception, as \
             early benefit in KUKA 2 DoF); does not: the other verdict; ?: our runs cannot tell \
             (a row not reached, nothing to protect from); (yes) / (no): the paper does not say, \
             ours is given; —: not measured. Other readings (`experiments/fidelity/readings.toml`: \
             the learner as the descendant code base reads it, the NAO 4 DoF arm models) and \
             other sets (`experiments/sets/conclusions.toml`, the band's \
             `experiments/sets/complexity.toml`): sets giving the paper's verdict (where the \
             paper is silent: giving yes) of those whose runs can tell, over all conditions, the \
             default learner among them.\n",
        );
        s.push_str("\n## The numbers that decide each conclusion\n");
        for it in &items {
            let _ = writeln!(
                s,
                "\n**C{}** {} ({}): {}.\n",
                it.number,
                it.statement,
                it.item.section,
                it.overall().name()
            );
            if it.conditions.is_empty() {
                s.push_str("- not measured in this archive\n");
            }
            for c in &it.conditions {
                let paper = match c.paper {
                    Some(true) => "yes",
                    Some(false) => "no",
                    None => "silent",
                };
                let _ = writeln!(
                    s,
                    "- {}: {} — {} (paper: {paper})",
                    c.condition,
                    c.standing().name(),
                    c.deciding
                );
            }
        }
        if let Some(cmp) = comparison {
            s.push_str("\n## Table 3, cell by cell\n\n");
            s.push_str(&agreement_table(cmp));
        }
        s.push_str("\n## Beyond the paper\n\n");
        for line in self.beyond() {
            let _ = writeln!(s, "- {line}");
        }
        s
    }

    /// The answers beyond the paper, one line each.
    pub fn beyond(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(line) = self.table3.and_then(statistics_line) {
            out.push(line);
        }
        if let Some(a) = self.table3 {
            out.push(divergence_line(a));
        }
        if let Some(line) = self
            .advice
            .and_then(|a| teachers_line("Advice quality (`fig-advice-quality`)", a))
        {
            out.push(line);
        }
        if let Some(line) = self
            .budgets
            .and_then(|a| teachers_line("Feedback budgets (`fig-budget`)", a))
        {
            out.push(line);
        }
        if let Some(line) = self.auto_l.map(auto_l_line) {
            out.push(line);
        }
        if let Some(line) = self.capacity.and_then(capacity_line) {
            out.push(line);
        }
        if let Some(t) = self.tasks {
            out.push(format!(
                "Initial-L heuristic across tasks (`fig-tasks`, docs/TASKS.md): {}.",
                t.summary()
            ));
        }
        out
    }
}

fn agreement_table(cmp: &PaperComparison) -> String {
    let mut s = String::from(
        "| condition | cells | agree | same sign | neither significant | only the paper's | only ours | opposite signs | not reached |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut rows = cmp.counts();
    rows.push(("total".to_owned(), cmp.total_counts()));
    for (condition, c) in rows {
        let total: usize = c.iter().sum();
        let _ = writeln!(
            s,
            "| {condition} | {total} | {} | {} | {} | {} | {} | {} | {} |",
            c[0] + c[1],
            c[0],
            c[1],
            c[2],
            c[3],
            c[4],
            c[5]
        );
    }
    s
}

fn statistics_line(a: &EffectAnalysis) -> Option<String> {
    let cmp = a.comparison.as_ref()?;
    let view = crate::paper::corrected::corrected(cmp, &a.robust);
    let sum = |f: fn(&crate::paper::corrected::CorrectedCondition) -> usize| -> usize {
        view.iter().map(f).sum()
    };
    Some(format!(
        "Statistics (`table3-robust.md`, `table3-vs-paper.md`): of our {} significant cells {} \
         survive Holm and {} Benjamini–Hochberg within each condition, and {} have less than 80 % \
         power at 20 agents; of the paper's {} significant cells at least {} survive BH and {} \
         Holm whatever their p-values, and at {} of them 20 agents detect the effect our agents \
         show less than 80 % of the time.",
        sum(|c| c.significant),
        sum(|c| c.after_holm),
        sum(|c| c.after_bh),
        sum(|c| c.significant_underpowered),
        sum(|c| c.paper_significant),
        sum(|c| c.paper_certain_bh),
        sum(|c| c.paper_certain_holm),
        sum(|c| c.paper_underpowered.len()),
    ))
}

/// Diverged learners and stuck agents at L = 0 and at the highest L, per condition.
fn divergence_line(a: &EffectAnalysis) -> String {
    let parts: Vec<String> = a
        .divergence
        .iter()
        .filter_map(|(condition, groups)| {
            let (base, high) = (groups.first()?, groups.last()?);
            let learners = |g: &feedfreq_stats::divergence::GroupDivergence| {
                format!(
                    "{} of {} learners diverged, {} stuck",
                    g.learned_diverged,
                    g.rise.n - g.stuck,
                    g.stuck
                )
            };
            Some(format!(
                "{condition} L = {}: {}; L = {}: {}",
                base.label,
                learners(base),
                high.label,
                learners(high)
            ))
        })
        .collect();
    format!(
        "Late divergence (`table3-divergence.md`; a learner reached a best below {:.0} %, a \
         diverged one then rose {:.0} points or more; stuck agents never learned): {}.",
        100.0 * feedfreq_stats::divergence::STUCK_BEST,
        100.0 * feedfreq_stats::divergence::DIVERGED_RISE,
        parts.join("; ")
    )
}

fn teachers_line(title: &str, a: &EffectAnalysis) -> Option<String> {
    let sweep = a.teachers.as_ref()?;
    let first = sweep.teachers.first()?;
    let conditions = first_appearance(sweep.rows.iter().map(|r| r.condition.as_str()));
    let parts: Vec<String> = conditions
        .iter()
        .map(|c| {
            let rows: Vec<_> = sweep.rows.iter().filter(|r| r.condition == *c).collect();
            let helping: Vec<_> = rows
                .iter()
                .filter(|r| r.benefit_lost_at().is_some())
                .collect();
            let under: Vec<String> = (1..sweep.teachers.len())
                .map(|t| {
                    // Under this teacher itself: a budget sweep is no ordered degradation, so
                    // a cell lost under a small budget can help again under a larger one.
                    let still = helping.iter().filter(|r| r.helps_under(t)).count();
                    format!("{} {still}", sweep.teachers[t])
                })
                .collect();
            let harmed = rows
                .iter()
                .filter(|r| r.harm_from().is_some_and(|i| i > 0))
                .count();
            format!(
                "{c}: {} help under `{first}`, still helping under {}; {harmed} harmful only under \
                 a worse teacher",
                helping.len(),
                under.join(", ")
            )
        })
        .collect();
    Some(format!(
        "{title}: (threshold, L) cells where L beats L = 0 under the same teacher; {}.",
        parts.join("; ")
    ))
}

fn auto_l_line(cmp: &ScheduleComparison) -> String {
    let (mut better, mut worse, mut same, mut unreached) = (0, 0, 0, 0);
    for r in &cmp.against_best {
        match r {
            AgainstBest::NotReached { .. } => unreached += 1,
            AgainstBest::Compared {
                mean_difference,
                p_value,
                ..
            } => match (*p_value < 0.05, *mean_difference > 0.0) {
                (true, true) => worse += 1,
                (true, false) => better += 1,
                (false, _) => same += 1,
            },
        }
    }
    let schedules = first_appearance(cmp.against_best.iter().filter_map(|r| match r {
        AgainstBest::Compared { schedule, .. } => Some(schedule.as_str()),
        AgainstBest::NotReached { .. } => None,
    }));
    format!(
        "Automatic L (`fig-auto-l`; schedules {}): against the best fixed L at each condition and \
         threshold, better in {better}, worse in {worse}, not significantly different in {same} \
         ({unreached} rows not reached).",
        schedules.join(", ")
    )
}

fn capacity_line(a: &EffectAnalysis) -> Option<String> {
    use crate::capacity::Onset;
    let agents = a.capacity.as_ref()?;
    let learned =
        |x: &&crate::capacity::AgentCapacity| x.best < feedfreq_stats::divergence::STUCK_BEST;
    let diverged: Vec<_> = agents
        .iter()
        .filter(|x| x.diverged)
        .filter(learned)
        .collect();
    let onset = |o: Onset| diverged.iter().filter(|x| x.onset() == Some(o)).count();
    Some(format!(
        "Capacity (`fig-capacity`): {} of {} learners diverged ({} agents stuck); in the diverged \
         learners the critic's TD-error variance blew up (×{}) before the rise in {}, in its epoch \
         in {}, after it in {}, never in {}.",
        diverged.len(),
        agents.iter().filter(learned).count(),
        agents.len() - agents.iter().filter(learned).count(),
        crate::capacity::TD_BLOWUP,
        onset(Onset::Before),
        onset(Onset::Same),
        onset(Onset::After),
        onset(Onset::Never)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn items_are_every_check_once_in_the_papers_order() {
        let ids: Vec<&str> = ITEMS.iter().map(|i| i.id).collect();
        for c in CONCLUSIONS.iter().chain(&BAND_CONCLUSIONS) {
            assert_eq!(ids.iter().filter(|i| **i == c.id).count(), 1, "{}", c.id);
        }
        assert_eq!(ids.len(), CONCLUSIONS.len() + BAND_CONCLUSIONS.len() + 1);
        assert_eq!(number("baseline_diverges"), Some(1));
        assert_eq!(number(ADAPTIVE), Some(11));
    }

    fn verdict(ours: Option<bool>, paper: Option<bool>, condition: &str) -> ConditionVerdict {
        ConditionVerdict {
            condition: condition.into(),
            ours,
            paper,
            deciding: String::new(),
        }
    }

    #[test]
    fn the_overall_verdict_counts_only_conditions_both_sides_tell() {
        let item = |conditions| ItemVerdict {
            number: 3,
            item: ITEMS[2],
            statement: "s",
            conditions,
            readings: None,
            sets: None,
        };
        let all = item(vec![
            verdict(Some(true), Some(true), "nao2"),
            verdict(Some(false), Some(false), "kuka2"),
            verdict(None, Some(true), "kuka4"),
            verdict(Some(true), None, "nao4"),
        ]);
        assert_eq!(all.overall(), Overall::Holds);
        let some = item(vec![
            verdict(Some(true), Some(true), "nao2"),
            verdict(Some(true), Some(false), "kuka2"),
        ]);
        assert_eq!(some.overall(), Overall::Partly);
        assert_eq!(
            some.line(),
            "conclusion C3 (s): partly (holds in nao2; not in kuka2)"
        );
        let none = item(vec![verdict(Some(false), Some(true), "nao2")]);
        assert_eq!(none.overall(), Overall::DoesNot);
        assert_eq!(
            item(vec![verdict(None, Some(true), "nao2")]).overall(),
            Overall::Untested
        );
    }

    #[test]
    fn agreeing_sets_give_the_papers_verdict() {
        let a = |condition: &str, paper, per_set| AcrossSets {
            condition: condition.into(),
            conclusion: &CONCLUSIONS[0],
            paper,
            per_set,
        };
        let rows = [
            a("nao2", Some(true), vec![Some(true), Some(false), None]),
            a("kuka2", Some(false), vec![Some(false), Some(false)]),
            // The paper silent: the sets where it holds.
            a("kuka4", None, vec![Some(true), Some(false)]),
        ];
        assert_eq!(agreeing(&rows), [(CONCLUSIONS[0].id, (4, 6))]);
    }
}
