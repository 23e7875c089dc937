//! The parameters file (`best.params.json`): learned values by name, as `egc learn`
//! writes them and `egc simulate --params` reads them.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::check::suggest::closest;
use crate::graph::EventGraph;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ParamsFile {
    pub version: u32,
    /// The objective these values reached, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<f64>,
    /// Parameter name (`C11.width_b`, `E1->C11.peak`) -> value.
    pub params: BTreeMap<String, f64>,
}

impl ParamsFile {
    pub fn new(graph: &EventGraph, values: &[f64], objective: Option<f64>) -> Self {
        ParamsFile {
            version: 1,
            objective: objective.filter(|v| v.is_finite()),
            params: graph
                .params
                .iter()
                .zip(values)
                .map(|(p, &v)| (p.name.clone(), v))
                .collect(),
        }
    }

    /// The values in the parameters file at `path` (`simulate --params`) as `graph`'s
    /// parameter vector; the error names the file, or every problem of its values.
    pub fn read_vector(path: &std::path::Path, graph: &EventGraph) -> Result<Vec<f64>, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
        let file: ParamsFile = serde_json::from_str(&text)
            .map_err(|e| format!("`{}` is not a parameters file: {e}", path.display()))?;
        file.to_vector(graph)
    }

    /// The parameter vector in the graph's order; every problem is named.
    pub(crate) fn to_vector(&self, graph: &EventGraph) -> Result<Vec<f64>, String> {
        let mut problems = Vec::new();
        for name in self.params.keys() {
            if !graph.params.iter().any(|p| &p.name == name) {
                let hint = closest(name, graph.params.iter().map(|p| p.name.as_str()))
                    .map(|s| format!(" (did you mean `{s}`?)"))
                    .unwrap_or_default();
                problems.push(format!("unknown parameter `{name}`{hint}"));
            }
        }
        let mut values = Vec::with_capacity(graph.params.len());
        for p in &graph.params {
            match self.params.get(&p.name) {
                Some(&v) if v.is_finite() => {
                    if v < p.lo || v > p.hi {
                        problems.push(format!(
                            "`{}` = {v} lies outside its range [{}, {}]",
                            p.name, p.lo, p.hi
                        ));
                    }
                    values.push(v);
                }
                Some(v) => problems.push(format!("`{}` has no finite value ({v})", p.name)),
                None => problems.push(format!("missing parameter `{}`", p.name)),
            }
        }
        if problems.is_empty() {
            Ok(values)
        } else {
            Err(format!(
                "the parameters file does not fit this graph ({} parameters expected, {} given):\n  {}",
                graph.params.len(),
                self.params.len(),
                problems.join("\n  ")
            ))
        }
    }
}
