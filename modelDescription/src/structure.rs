//! Derivation of `ModelStructure` from the variable table.
//!
//! A hand-written ModelStructure drifts from the variables as soon as one is added or
//! reordered, and its indices are 1-based positions in ModelVariables, not value references,
//! which is easy to get wrong. So the lists are computed: which variables appear follows from
//! causality and `initial` (FMI 2.0 section 2.2.8), and only the dependencies, which are a
//! property of the model's equations, come from the caller.

use crate::{Causality, Initial, ModelStructure, ScalarVariable, Unknown};

impl ModelStructure {
    /// Computes Outputs and InitialUnknowns for a co-simulation model.
    ///
    /// - Outputs: every variable with causality `output`, in ModelVariables order, with
    ///   `dependencies` from `output_deps`.
    /// - InitialUnknowns: every output whose effective `initial` is `approx` or `calculated`
    ///   and every `calculatedParameter`, sorted by index, with `dependencies` from
    ///   `initial_deps`.
    /// - Derivatives stays empty: continuous states are exposed only by ModelExchange, which
    ///   this derivation does not cover.
    ///
    /// The closures return 1-based ModelVariables indices ([`ModelStructure::index_of`]);
    /// `None` omits the attribute ("depends on all knowns"), `Some(vec![])` declares that the
    /// unknown depends on no known. `dependenciesKind` is left absent.
    pub fn derive(
        vars: &[ScalarVariable],
        output_deps: impl Fn(&ScalarVariable) -> Option<Vec<u32>>,
        initial_deps: impl Fn(&ScalarVariable) -> Option<Vec<u32>>,
    ) -> ModelStructure {
        let indexed = || (1u32..).zip(vars.iter());
        let outputs = indexed()
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(index, v)| Unknown {
                index,
                dependencies: output_deps(v),
                dependencies_kind: None,
            })
            .collect();
        let initial_unknowns = indexed()
            .filter(|(_, v)| is_required_initial_unknown(v))
            .map(|(index, v)| Unknown {
                index,
                dependencies: initial_deps(v),
                dependencies_kind: None,
            })
            .collect();
        ModelStructure {
            outputs,
            derivatives: Vec::new(),
            initial_unknowns,
        }
    }

    /// The 1-based ModelVariables index of the variable with this name.
    pub fn index_of(vars: &[ScalarVariable], name: &str) -> Option<u32> {
        let position = vars.iter().position(|v| v.name == name)?;
        u32::try_from(position + 1).ok()
    }

    /// The 1-based ModelVariables indices of these names, in the given order; `None` if any
    /// name is not a variable.
    pub fn indices_of(vars: &[ScalarVariable], names: &[&str]) -> Option<Vec<u32>> {
        names
            .iter()
            .map(|n| ModelStructure::index_of(vars, n))
            .collect()
    }
}

/// Whether FMI 2.0 section 2.2.8 requires the variable in InitialUnknowns, leaving aside the
/// ModelExchange states and state derivatives: outputs with `initial` approx or calculated,
/// and calculated parameters.
pub(crate) fn is_required_initial_unknown(v: &ScalarVariable) -> bool {
    match v.causality {
        Causality::Output => matches!(
            v.effective_initial(),
            Some(Initial::Approx | Initial::Calculated)
        ),
        Causality::CalculatedParameter => true,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{minimal_model, real};
    use crate::{ModelDescription, Variability};

    /// 1 k (parameter), 2 u (input), 3 y (output, calculated by default), 4 ye (output,
    /// exact), 5 cp (calculatedParameter), 6 ya (output, approx), 7 s (local).
    fn table() -> Vec<ScalarVariable> {
        use Causality::*;
        use Variability::*;
        vec![
            real("k", 10, Parameter, Fixed, Some(Initial::Exact), Some(2.0)),
            real("u", 11, Input, Continuous, None, Some(0.0)),
            real("y", 12, Output, Continuous, None, None),
            real("ye", 13, Output, Discrete, Some(Initial::Exact), Some(1.0)),
            real("cp", 14, CalculatedParameter, Tunable, None, None),
            real(
                "ya",
                15,
                Output,
                Continuous,
                Some(Initial::Approx),
                Some(0.5),
            ),
            real("s", 16, Local, Continuous, None, None),
        ]
    }

    fn unknown(index: u32, dependencies: Option<Vec<u32>>) -> Unknown {
        Unknown {
            index,
            dependencies,
            dependencies_kind: None,
        }
    }

    #[test]
    fn derive_lists_outputs_in_order_and_required_initial_unknowns() {
        let vars = table();
        let k = ModelStructure::index_of(&vars, "k").unwrap();
        let ms = ModelStructure::derive(
            &vars,
            |v| match v.name.as_str() {
                "y" => Some(vec![]),
                "ya" => ModelStructure::indices_of(&vars, &["u"]),
                _ => None,
            },
            |v| match v.name.as_str() {
                "y" | "cp" => Some(vec![k]),
                _ => None,
            },
        );
        assert_eq!(
            ms.outputs,
            vec![
                unknown(3, Some(vec![])),
                unknown(4, None),
                unknown(6, Some(vec![2]))
            ]
        );
        assert_eq!(
            ms.initial_unknowns,
            vec![
                unknown(3, Some(vec![1])),
                unknown(5, Some(vec![1])),
                unknown(6, None)
            ]
        );
        assert!(ms.derivatives.is_empty());
    }

    #[test]
    fn derived_structure_is_written_with_empty_dependencies_and_validates() {
        let vars = table();
        let mut md = minimal_model();
        md.model_structure = ModelStructure::derive(&vars, |_| Some(vec![]), |_| None);
        md.model_variables = vars;
        let xml = md.to_xml();
        assert!(
            xml.contains("<Outputs>\n      <Unknown index=\"3\" dependencies=\"\"/>"),
            "{xml}"
        );
        assert!(xml.contains("<InitialUnknowns>\n      <Unknown index=\"3\"/>\n      <Unknown index=\"5\"/>\n      <Unknown index=\"6\"/>\n    </InitialUnknowns>"), "{xml}");
        assert_eq!(md.validate(), vec![]);
        assert_eq!(ModelDescription::from_xml(&xml).unwrap(), md);
    }

    #[test]
    fn index_helpers_are_one_based_and_reject_unknown_names() {
        let vars = table();
        assert_eq!(ModelStructure::index_of(&vars, "k"), Some(1));
        assert_eq!(ModelStructure::index_of(&vars, "s"), Some(7));
        assert_eq!(ModelStructure::index_of(&vars, "nope"), None);
        assert_eq!(
            ModelStructure::indices_of(&vars, &["s", "u"]),
            Some(vec![7, 2])
        );
        assert_eq!(ModelStructure::indices_of(&vars, &["s", "nope"]), None);
        let mut md = minimal_model();
        md.model_variables = vars;
        assert_eq!(md.index_of("cp"), Some(5));
        assert_eq!(md.variable_at(5).map(|v| v.name.as_str()), Some("cp"));
        assert!(md.variable_at(0).is_none());
        assert!(md.variable_at(8).is_none());
    }

    #[test]
    fn derive_of_no_variables_is_empty() {
        let ms = ModelStructure::derive(&[], |_| None, |_| None);
        assert_eq!(ms, ModelStructure::default());
    }
}
