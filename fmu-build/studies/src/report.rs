//! The summary of a passage's rows as `summary.json` has it: the figures the rows give
//! ([`slabtrack::summary::Figures`], by column name), the engineering indices
//! ([`crate::indices`]), their `limits` and `assessment`. `slabtrack solve`, `slabtrack cosim`
//! and the Python package's `solve` fold their rows into one [`RowSummary`] each, so that
//! their summaries agree key for key.

use serde_json::{Map, Value};
use slabtrack::summary::{Figures, Summary};

use crate::indices::{Indices, Limits};

/// The running summary of a table's rows.
#[derive(Clone, Debug)]
pub struct RowSummary {
    figures: Figures,
    indices: Indices,
    limits: Limits,
}

impl RowSummary {
    /// The summary of rows of `columns`, assessed against `limits`, ΔP/P against the static
    /// wheel load P₀ (`None`: each wheel's force in the first row).
    pub fn new(columns: &[String], limits: Limits, static_wheel_load: Option<f64>) -> Self {
        RowSummary {
            figures: Figures::new(columns),
            indices: Indices::new(columns, static_wheel_load)
                .with_sperling_record(limits.sperling_record),
            limits,
        }
    }

    /// Folds in one row (one value per column). Allocates nothing.
    pub fn push(&mut self, row: &[f64]) {
        self.figures.push(row);
        self.indices.push(row);
    }

    /// The figures and indices of the rows so far, with the limits and the assessment: a
    /// figure whose column is absent is `null`, the per-rail extremes appear on two rails only.
    pub fn json(&self) -> Map<String, Value> {
        let mut figures = Summary::default();
        self.figures.fill(&mut figures);
        let all = match serde_json::to_value(&figures) {
            Ok(Value::Object(map)) => map,
            _ => Map::new(),
        };
        let mut s: Map<String, Value> = Figures::KEYS
            .iter()
            .copied()
            .chain(slabtrack::outputs::structure_keys())
            .map(|k| (k.to_string(), all.get(k).cloned().unwrap_or(Value::Null)))
            .collect();
        for k in Figures::RAIL_KEYS {
            if let Some(v) = all.get(k) {
                s.insert(k.to_string(), v.clone());
            }
        }
        let values = self.indices.values();
        s.extend(values.json());
        s.insert("limits".into(), self.limits.json());
        s.insert("assessment".into(), values.assess(&self.limits).json());
        s
    }
}
