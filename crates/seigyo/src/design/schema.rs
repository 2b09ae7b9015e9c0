//! The tables of choices (methods, rules, forms, structures, pole patterns, criteria) for front ends
//! that list them.

use serde::Serialize;

use super::method::{MethodKind, TuneRule};
use super::names::StructureKind;
use crate::pid::{Criterion, Form, Placement};

/// Every table of choices, for front ends that list them (the studio's `/api/schema`).
#[derive(Clone, Debug, Serialize)]
pub struct Schema {
    /// Design methods.
    pub methods: Vec<super::names::Choice>,
    /// Tuning rules.
    pub rules: Vec<super::names::Choice>,
    /// Controller forms.
    pub forms: Vec<super::names::Choice>,
    /// PID structures.
    pub structures: Vec<super::names::Choice>,
    /// Pole patterns.
    pub placements: Vec<super::names::Choice>,
    /// Integral criteria.
    pub criteria: Vec<super::names::Choice>,
    /// Each method's parameters (the keys of a design file's `[[design]]` table) as a JSON Schema
    /// (draft 2020-12, from the parameter structs and their doc comments), keyed by the method's name.
    pub params: std::collections::BTreeMap<&'static str, schemars::Schema>,
}

/// The tables of choices.
pub fn schema() -> Schema {
    use super::names::choices;
    Schema {
        methods: choices(MethodKind::ALL, MethodKind::name, MethodKind::label),
        rules: choices(TuneRule::ALL, TuneRule::name, TuneRule::label),
        forms: choices(Form::ALL, Form::name, Form::label),
        structures: choices(
            StructureKind::ALL,
            StructureKind::name,
            StructureKind::label,
        ),
        placements: choices(Placement::ALL, Placement::name, Placement::label),
        criteria: choices(Criterion::ALL, Criterion::name, Criterion::label),
        params: MethodKind::ALL
            .iter()
            .map(|k| (k.name(), k.params_schema()))
            .collect(),
    }
}
