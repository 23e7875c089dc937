//! `lineage.csv`: every structure every run tried, one row each, in run order and, in
//! a run, in the order tried.
//!
//! Columns: `run`; `structure` (its index in the run; 0 is the given graph); `parent`
//! (empty for the given graph); `mutation` (`add-node`, `remove-node`, `re-anchor`,
//! empty for the given graph) and `change` (what it did, in words); `niche`; `status`
//! (`tuned`, `tuning` when the run was interrupted, `rejected` when the checker found
//! errors: never evaluated); `parameters`, `nodes`, `edges` (its size); `evaluations`
//! spent on it; `best_fitness` (empty when none gave a number); `rejection` (the
//! checker's first error, for a rejected one).

use super::run::Run;

pub const LINEAGE_HEADER: &str = "run,structure,parent,mutation,change,niche,status,parameters,nodes,edges,evaluations,best_fitness,rejection";

fn field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn opt<T: std::fmt::Display>(v: Option<T>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

/// The lineage file of `runs`.
pub(crate) fn lineage_csv(runs: &[Run]) -> String {
    let mut out = format!("{LINEAGE_HEADER}\n");
    for r in runs {
        for s in &r.state.structures {
            let row = [
                r.state.run.to_string(),
                s.id.to_string(),
                opt(s.parent),
                s.mutation.as_ref().map_or("", |m| m.kind()).to_string(),
                field(&s.mutation.as_ref().map_or(String::new(), |m| m.describe())),
                opt(s.niche),
                s.status.name().to_string(),
                s.parameters.to_string(),
                s.nodes.to_string(),
                s.edges.to_string(),
                s.evaluations.to_string(),
                s.best_fitness.map_or(String::new(), |f| format!("{f:?}")),
                field(s.rejection.as_deref().unwrap_or("")),
            ];
            out.push_str(&row.join(","));
            out.push('\n');
        }
    }
    out
}
