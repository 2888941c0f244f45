//! Rules of FMI 2.0 that the data model and the schema do not enforce.
//!
//! Each problem is an [`Severity::Error`] when the standard forbids it and an importer could
//! act wrongly on it (an index out of range, an undefined unit, a start value where none is
//! allowed), and a [`Severity::Warning`] when files from established exporters commonly have
//! it and an importer can still proceed safely (an output missing from Outputs or
//! InitialUnknowns, an input without start value, value references shared by aliases).
//! Our own FMUs are held to an empty list.
//!
//! The causality/variability/initial rules follow the table of FMI 2.0 section 2.2.7, the
//! ModelStructure rules section 2.2.8.

use std::collections::{HashMap, HashSet};
use std::fmt;

use xml_base::is_xml_char;
use xml_base::xs::is_date_time;

use crate::structure::is_required_initial_unknown;
use crate::write::{causality_name, initial_name, variability_name};
use crate::{
    allowed_initials, is_legal_combination, BaseType, Causality, Initial, ModelDescription,
    ScalarVariable, SimpleTypeKind, Unknown, Variability, VariableType,
};

/// How bad a [`Problem`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Severity {
    /// The standard is broken in a way importers usually tolerate.
    Warning,
    /// The standard is broken in a way that can make an importer act wrongly.
    Error,
}

/// What a [`Problem`] is about, for an importer that reports some kinds apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ProblemKind {
    /// Any rule but the ones below.
    #[default]
    General,
    /// Two variables of one base type share a value reference: aliases, legal in FMI 2.0
    /// and common (a 20-sim FMU has hundreds), reported so that a reader knows.
    Alias,
}

/// One finding of [`ModelDescription::validate`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    pub severity: Severity,
    pub kind: ProblemKind,
    pub message: String,
}

impl Problem {
    /// Whether this is a [`Severity::Error`].
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let label = match self.severity {
            Severity::Warning => "warning",
            Severity::Error => "error",
        };
        write!(f, "{label}: {}", self.message)
    }
}

impl ModelDescription {
    /// Checks the rules of the standard that an importer and our tests rely on; an empty list
    /// means none is broken. See the module documentation for what is an error and what a
    /// warning.
    pub fn validate(&self) -> Vec<Problem> {
        let mut report = Report(Vec::new());
        self.check_header(&mut report);
        self.check_texts(&mut report);
        self.check_units_and_types(&mut report);
        self.check_default_experiment(&mut report);
        self.check_variables(&mut report);
        self.check_model_structure(&mut report);
        report.0
    }

    fn check_header(&self, r: &mut Report) {
        if !self.fmi_version.starts_with("2.") {
            r.error(format!(
                "fmiVersion \"{}\" is not FMI 2.0",
                self.fmi_version
            ));
        }
        if self.model_name.is_empty() {
            r.error("modelName is empty".into());
        }
        if self.guid.is_empty() {
            r.error("guid is empty".into());
        }
        if self.co_simulation.is_none() && self.model_exchange.is_none() {
            r.error("there is neither a CoSimulation nor a ModelExchange element".into());
        }
        let identifiers = [
            (
                "CoSimulation",
                self.co_simulation.as_ref().map(|c| &c.model_identifier),
            ),
            (
                "ModelExchange",
                self.model_exchange.as_ref().map(|m| &m.model_identifier),
            ),
        ];
        for (element, identifier) in identifiers {
            if let Some(id) = identifier {
                if !is_c_identifier(id) {
                    r.error(format!(
                        "{element} modelIdentifier \"{id}\" is not a valid C identifier"
                    ));
                }
            }
        }
        if let Some(date) = &self.generation_date_and_time {
            if !is_date_time(date) {
                r.error(format!(
                    "generationDateAndTime \"{date}\" is not an xs:dateTime such as 2024-05-01T12:00:00Z"
                ));
            }
        }
        if let Some(convention) = &self.variable_naming_convention {
            if convention != "flat" && convention != "structured" {
                r.error(format!(
                    "variableNamingConvention \"{convention}\" is neither \"flat\" nor \"structured\""
                ));
            }
        }
    }

    /// Every text must be representable in XML 1.0 (the writer replaces what is not).
    fn check_texts(&self, r: &mut Report) {
        let mut texts: Vec<(String, &str)> = vec![
            ("fmiVersion".into(), &self.fmi_version),
            ("modelName".into(), &self.model_name),
            ("guid".into(), &self.guid),
        ];
        let optional = [
            ("description", &self.description),
            ("author", &self.author),
            ("version", &self.version),
            ("copyright", &self.copyright),
            ("license", &self.license),
            ("generationTool", &self.generation_tool),
            ("generationDateAndTime", &self.generation_date_and_time),
            ("variableNamingConvention", &self.variable_naming_convention),
        ];
        for (what, text) in optional {
            if let Some(t) = text {
                texts.push((what.into(), t));
            }
        }
        for unit in &self.unit_definitions {
            texts.push(("a Unit name".into(), &unit.name));
        }
        for t in &self.type_definitions {
            texts.push((format!("SimpleType \"{}\"", t.name), &t.name));
            if let Some(d) = &t.description {
                texts.push((format!("the description of SimpleType \"{}\"", t.name), d));
            }
            match &t.kind {
                SimpleTypeKind::Real { quantity, unit, .. } => {
                    texts.extend(
                        quantity
                            .as_deref()
                            .map(|q| (format!("the quantity of SimpleType \"{}\"", t.name), q)),
                    );
                    texts.extend(
                        unit.as_deref()
                            .map(|u| (format!("the unit of SimpleType \"{}\"", t.name), u)),
                    );
                }
                SimpleTypeKind::Integer { quantity, .. } => {
                    texts.extend(
                        quantity
                            .as_deref()
                            .map(|q| (format!("the quantity of SimpleType \"{}\"", t.name), q)),
                    );
                }
                SimpleTypeKind::Enumeration { quantity, items } => {
                    texts.extend(
                        quantity
                            .as_deref()
                            .map(|q| (format!("the quantity of SimpleType \"{}\"", t.name), q)),
                    );
                    for item in items {
                        texts.push((
                            format!("an Item name of SimpleType \"{}\"", t.name),
                            &item.name,
                        ));
                        if let Some(d) = &item.description {
                            texts.push((format!("the description of Item \"{}\"", item.name), d));
                        }
                    }
                }
                SimpleTypeKind::Boolean | SimpleTypeKind::String => {}
            }
        }
        for c in &self.log_categories {
            texts.push(("a Category name".into(), &c.name));
            if let Some(d) = &c.description {
                texts.push((format!("the description of Category \"{}\"", c.name), d));
            }
        }
        for v in &self.model_variables {
            texts.push(("a variable name".into(), &v.name));
            if let Some(d) = &v.description {
                texts.push((format!("the description of variable \"{}\"", v.name), d));
            }
            let typed: [Option<&str>; 3] = match &v.ty {
                VariableType::Real {
                    unit, display_unit, ..
                } => [
                    v.ty.declared_type(),
                    unit.as_deref(),
                    display_unit.as_deref(),
                ],
                VariableType::String { start, .. } => {
                    [v.ty.declared_type(), start.as_deref(), None]
                }
                _ => [v.ty.declared_type(), None, None],
            };
            for text in typed.into_iter().flatten() {
                texts.push((format!("an attribute of variable \"{}\"", v.name), text));
            }
        }
        for (what, text) in texts {
            if let Some(c) = text.chars().find(|&c| !is_xml_char(c)) {
                r.error(format!(
                    "{what} contains U+{:04X}, which XML 1.0 cannot represent",
                    u32::from(c)
                ));
            }
        }
    }

    fn check_units_and_types(&self, r: &mut Report) {
        let mut unit_names = HashSet::new();
        for unit in &self.unit_definitions {
            if !unit_names.insert(unit.name.as_str()) {
                r.error(format!("Unit \"{}\" is defined more than once", unit.name));
            }
            if let Some(b) = &unit.base_unit {
                if !b.factor.is_finite() || b.factor == 0.0 {
                    r.error(format!(
                        "Unit \"{}\": BaseUnit factor {} is not a finite nonzero number",
                        unit.name,
                        b.factor.shown()
                    ));
                }
                if !b.offset.is_finite() {
                    r.error(format!(
                        "Unit \"{}\": BaseUnit offset is not finite",
                        unit.name
                    ));
                }
            }
        }
        let mut type_names = HashSet::new();
        for t in &self.type_definitions {
            let what = format!("SimpleType \"{}\"", t.name);
            if !type_names.insert(t.name.as_str()) {
                r.error(format!("{what} is defined more than once"));
            }
            match &t.kind {
                SimpleTypeKind::Real { unit, min, max, .. } => {
                    if let Some(u) = unit {
                        if !unit_names.contains(u.as_str()) {
                            r.error(format!(
                                "{what}: unit \"{u}\" is not defined in UnitDefinitions"
                            ));
                        }
                    }
                    check_finite(r, &what, &[("min", *min), ("max", *max)]);
                    check_range(r, &what, *min, *max, None);
                }
                SimpleTypeKind::Integer { min, max, .. } => check_range(r, &what, *min, *max, None),
                SimpleTypeKind::Enumeration { items, .. } => {
                    if items.is_empty() {
                        r.error(format!("{what}: an Enumeration needs at least one Item"));
                    }
                    let mut names = HashSet::new();
                    let mut values = HashSet::new();
                    for item in items {
                        if !names.insert(item.name.as_str()) {
                            r.error(format!("{what}: Item name \"{}\" is not unique", item.name));
                        }
                        if !values.insert(item.value) {
                            r.error(format!("{what}: Item value {} is not unique", item.value));
                        }
                    }
                }
                SimpleTypeKind::Boolean | SimpleTypeKind::String => {}
            }
        }
        let mut categories = HashSet::new();
        for c in &self.log_categories {
            if !categories.insert(c.name.as_str()) {
                r.error(format!(
                    "log category \"{}\" is defined more than once",
                    c.name
                ));
            }
        }
    }

    fn check_default_experiment(&self, r: &mut Report) {
        let Some(de) = &self.default_experiment else {
            return;
        };
        let what = "DefaultExperiment";
        check_finite(
            r,
            what,
            &[
                ("startTime", de.start_time),
                ("stopTime", de.stop_time),
                ("tolerance", de.tolerance),
                ("stepSize", de.step_size),
            ],
        );
        if let (Some(start), Some(stop)) = (de.start_time, de.stop_time) {
            if stop < start {
                r.error(format!(
                    "{what}: stopTime {} is before startTime {}",
                    stop.shown(),
                    start.shown()
                ));
            }
        }
        for (name, value) in [("tolerance", de.tolerance), ("stepSize", de.step_size)] {
            if let Some(x) = value {
                if x <= 0.0 {
                    r.error(format!("{what}: {name} {} is not positive", x.shown()));
                }
            }
        }
    }

    fn check_variables(&self, r: &mut Report) {
        let units: HashSet<&str> = self
            .unit_definitions
            .iter()
            .map(|u| u.name.as_str())
            .collect();
        let mut names: HashMap<&str, usize> = HashMap::new();
        let mut references: HashMap<(u32, BaseType), &str> = HashMap::new();
        let mut independents = 0;
        for (position, v) in self.model_variables.iter().enumerate() {
            let index = position + 1;
            let what = format!("variable \"{}\"", v.name);
            if v.name.is_empty() {
                r.error(format!("variable {index} has an empty name"));
            }
            if let Some(first) = names.insert(&v.name, index) {
                r.error(format!(
                    "variable name \"{}\" is used by variables {first} and {index}",
                    v.name
                ));
            }
            let base = v.ty.base_type();
            match references.get(&(v.value_reference, base)) {
                Some(other) => r.alias(format!(
                    "variables \"{other}\" and \"{}\" share valueReference {} of type {base:?} (aliases)",
                    v.name, v.value_reference
                )),
                None => {
                    references.insert((v.value_reference, base), &v.name);
                }
            }
            if v.causality == Causality::Independent {
                independents += 1;
                if base != BaseType::Real {
                    r.error(format!("{what} is independent and must be of type Real"));
                }
            }
            self.check_causality_variability_initial(r, v, &what);
            self.check_declared_type(r, v, &what, &units);
            check_values(r, v, &what, self.model_variables.len());
        }
        if independents > 1 {
            r.error(format!(
                "{independents} variables have causality=\"independent\"; at most one may"
            ));
        }
    }

    fn check_causality_variability_initial(&self, r: &mut Report, v: &ScalarVariable, what: &str) {
        let (c, va) = (v.causality, v.variability);
        if !is_legal_combination(c, va) {
            r.error(format!(
                "{what}: causality=\"{}\" with variability=\"{}\" is not allowed",
                causality_name(c),
                variability_name(va)
            ));
        }
        if v.ty.base_type() != BaseType::Real && va == Variability::Continuous {
            r.error(format!(
                "{what} is of type {:?} and must not have variability=\"continuous\" (the default when the attribute is absent)",
                v.ty.base_type()
            ));
        }
        if let Some(initial) = v.initial {
            let allowed = allowed_initials(c, va);
            if is_legal_combination(c, va) && !allowed.contains(&initial) {
                let allowed_text = if allowed.is_empty() {
                    "no initial attribute".to_owned()
                } else {
                    let names: Vec<&str> = allowed.iter().map(|&i| initial_name(i)).collect();
                    format!("initial {}", names.join(" or "))
                };
                r.error(format!(
                    "{what}: initial=\"{}\" is not allowed with causality=\"{}\" and variability=\"{}\" (allowed: {allowed_text})",
                    initial_name(initial),
                    causality_name(c),
                    variability_name(va)
                ));
            }
        }
        let has_start = v.ty.has_start();
        match (c, v.effective_initial()) {
            (Causality::Input, _) if !has_start => {
                r.warning(format!("input {what} has no start value"));
            }
            (Causality::Independent, _) if has_start => {
                r.error(format!(
                    "{what} is independent and must not have a start value"
                ));
            }
            (_, Some(initial @ (Initial::Exact | Initial::Approx))) if !has_start => {
                r.error(format!(
                    "{what} has initial=\"{}\"{} but no start value",
                    initial_name(initial),
                    if v.initial.is_none() {
                        " (default)"
                    } else {
                        ""
                    }
                ));
            }
            (_, Some(Initial::Calculated)) if has_start => {
                r.error(format!(
                    "{what} has initial=\"calculated\"{} and must not have a start value",
                    if v.initial.is_none() {
                        " (default)"
                    } else {
                        ""
                    }
                ));
            }
            _ => {}
        }
    }

    fn check_declared_type(
        &self,
        r: &mut Report,
        v: &ScalarVariable,
        what: &str,
        units: &HashSet<&str>,
    ) {
        let declared = v.ty.declared_type().and_then(|name| {
            let found = self.simple_type(name);
            match found {
                None => r.error(format!(
                    "{what}: declaredType \"{name}\" is not defined in TypeDefinitions"
                )),
                Some(t) if t.kind.base_type() != v.ty.base_type() => r.error(format!(
                    "{what}: declaredType \"{name}\" is a {:?} type, but the variable is {:?}",
                    t.kind.base_type(),
                    v.ty.base_type()
                )),
                Some(_) => {}
            }
            found
        });
        match &v.ty {
            VariableType::Real {
                unit, display_unit, ..
            } => {
                let inherited = match declared.map(|t| &t.kind) {
                    Some(SimpleTypeKind::Real { unit, .. }) => unit.as_deref(),
                    _ => None,
                };
                if let Some(u) = unit.as_deref().or(inherited) {
                    if !units.contains(u) {
                        r.error(format!(
                            "{what}: unit \"{u}\" is not defined in UnitDefinitions"
                        ));
                    }
                }
                if let Some(d) = display_unit {
                    r.warning(format!(
                        "{what}: displayUnit \"{d}\" cannot be checked, DisplayUnit definitions are not kept"
                    ));
                }
            }
            VariableType::Enumeration {
                start: Some(start), ..
            } => {
                if let Some(SimpleTypeKind::Enumeration { items, .. }) = declared.map(|t| &t.kind) {
                    if !items.iter().any(|i| i.value == *start) {
                        r.error(format!(
                            "{what}: start {start} is not the value of an Item of \"{}\"",
                            v.ty.declared_type().unwrap_or_default()
                        ));
                    }
                }
            }
            _ => {}
        }
    }

    fn check_model_structure(&self, r: &mut Report) {
        let vars = &self.model_variables;
        let ms = &self.model_structure;
        let lists: [(&str, &[Unknown]); 3] = [
            ("Outputs", &ms.outputs),
            ("Derivatives", &ms.derivatives),
            ("InitialUnknowns", &ms.initial_unknowns),
        ];
        for (list, unknowns) in lists {
            let mut seen = HashSet::new();
            for u in unknowns {
                check_unknown(r, list, u, vars.len());
                if !seen.insert(u.index) {
                    r.error(format!(
                        "ModelStructure/{list} lists index {} more than once",
                        u.index
                    ));
                }
            }
        }
        let at = |index: u32| self.variable_at(index);

        for u in &ms.outputs {
            if let Some(v) = at(u.index) {
                if v.causality != Causality::Output {
                    r.error(format!(
                        "ModelStructure/Outputs lists index {} (\"{}\"), which is not an output",
                        u.index, v.name
                    ));
                }
            }
        }
        let listed: HashSet<u32> = ms.outputs.iter().map(|u| u.index).collect();
        for (index, v) in (1u32..).zip(vars) {
            if v.causality == Causality::Output && !listed.contains(&index) {
                r.warning(format!(
                    "output \"{}\" (index {index}) is not listed in ModelStructure/Outputs",
                    v.name
                ));
            }
        }

        // States and state derivatives of ModelExchange join the required InitialUnknowns
        // when their initial is approx or calculated (section 2.2.8).
        let mut required: Vec<(u32, &str)> = (1u32..)
            .zip(vars)
            .filter(|(_, v)| is_required_initial_unknown(v))
            .map(|(i, v)| {
                let why = if v.causality == Causality::Output {
                    "an output with initial approx or calculated"
                } else {
                    "a calculatedParameter"
                };
                (i, why)
            })
            .collect();
        let solved = |v: &ScalarVariable| {
            matches!(
                v.effective_initial(),
                Some(Initial::Approx | Initial::Calculated)
            )
        };
        for u in &ms.derivatives {
            let Some(v) = at(u.index) else { continue };
            match &v.ty {
                VariableType::Real {
                    derivative: Some(state),
                    ..
                } => {
                    if solved(v) {
                        required.push((u.index, "a state derivative with initial approx or calculated"));
                    }
                    if at(*state).is_some_and(solved) {
                        required.push((*state, "a state with initial approx or calculated"));
                    }
                }
                _ => r.error(format!(
                    "ModelStructure/Derivatives lists index {} (\"{}\"), which has no derivative attribute",
                    u.index, v.name
                )),
            }
        }
        required.sort_by_key(|&(i, _)| i);
        required.dedup_by_key(|&mut (i, _)| i);
        let listed: HashSet<u32> = ms.initial_unknowns.iter().map(|u| u.index).collect();
        for &(index, why) in &required {
            if !listed.contains(&index) {
                let name = at(index).map_or("", |v| v.name.as_str());
                r.warning(format!(
                    "variable \"{name}\" (index {index}) is {why} and must be listed in ModelStructure/InitialUnknowns"
                ));
            }
        }
        for u in &ms.initial_unknowns {
            if let Some(v) = at(u.index) {
                if !required.iter().any(|&(i, _)| i == u.index) {
                    r.warning(format!(
                        "ModelStructure/InitialUnknowns lists index {} (\"{}\"), which is not an unknown of initialization",
                        u.index, v.name
                    ));
                }
            }
        }
        if ms
            .initial_unknowns
            .windows(2)
            .any(|w| w[0].index > w[1].index)
        {
            r.warning("ModelStructure/InitialUnknowns is not sorted by index".into());
        }
    }
}

struct Report(Vec<Problem>);

impl Report {
    fn error(&mut self, message: String) {
        self.0.push(Problem {
            severity: Severity::Error,
            kind: ProblemKind::General,
            message,
        });
    }

    fn warning(&mut self, message: String) {
        self.0.push(Problem {
            severity: Severity::Warning,
            kind: ProblemKind::General,
            message,
        });
    }

    fn alias(&mut self, message: String) {
        self.0.push(Problem {
            severity: Severity::Warning,
            kind: ProblemKind::Alias,
            message,
        });
    }
}

/// The dependencies kinds of FMI 2.0 section 2.2.8.
const DEPENDENCIES_KINDS: [&str; 5] = ["dependent", "constant", "fixed", "tunable", "discrete"];

fn check_unknown(r: &mut Report, list: &str, u: &Unknown, n: usize) {
    let in_range = |i: u32| i >= 1 && usize::try_from(i).is_ok_and(|i| i <= n);
    if !in_range(u.index) {
        r.error(format!(
            "ModelStructure/{list}: Unknown index {} is out of range 1..={n}",
            u.index
        ));
    }
    if let Some(deps) = &u.dependencies {
        for &d in deps {
            if !in_range(d) {
                r.error(format!(
                    "ModelStructure/{list}: Unknown {} has dependency {d} out of range 1..={n}",
                    u.index
                ));
            }
        }
    }
    if let Some(kinds) = &u.dependencies_kind {
        match &u.dependencies {
            None => r.error(format!(
                "ModelStructure/{list}: Unknown {} has dependenciesKind without dependencies",
                u.index
            )),
            Some(deps) if deps.len() != kinds.len() => r.error(format!(
                "ModelStructure/{list}: Unknown {} has {} dependencies but {} dependenciesKind",
                u.index,
                deps.len(),
                kinds.len()
            )),
            Some(_) => {}
        }
        for kind in kinds {
            if !DEPENDENCIES_KINDS.contains(&kind.as_str()) {
                r.error(format!(
                    "ModelStructure/{list}: Unknown {} has dependenciesKind \"{kind}\", not one of {}",
                    u.index,
                    DEPENDENCIES_KINDS.join(", ")
                ));
            }
        }
    }
}

fn check_finite(r: &mut Report, what: &str, values: &[(&str, Option<f64>)]) {
    for &(name, value) in values {
        if let Some(x) = value {
            if !x.is_finite() {
                r.error(format!(
                    "{what}: {name} is {}, not a finite number",
                    x.shown()
                ));
            }
        }
    }
}

/// min <= max, and min <= start <= max where given.
fn check_range<T: PartialOrd + Shown + Copy>(
    r: &mut Report,
    what: &str,
    min: Option<T>,
    max: Option<T>,
    start: Option<T>,
) {
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            r.error(format!(
                "{what}: min {} is greater than max {}",
                lo.shown(),
                hi.shown()
            ));
        }
    }
    if let Some(s) = start {
        if min.is_some_and(|lo| s < lo) || max.is_some_and(|hi| s > hi) {
            let lo = min.map_or("-".to_owned(), Shown::shown);
            let hi = max.map_or("-".to_owned(), Shown::shown);
            r.error(format!(
                "{what}: start {} is outside [{lo}, {hi}]",
                s.shown()
            ));
        }
    }
}

/// A number as messages show it: integers in full, floats in their shortest round-trip form
/// with an exponent for very large and very small magnitudes (`1e300`, `5e-324`, never
/// hundreds of digits) and without a trailing `.0` (`2`, `0.5`, `-0`, `NaN`, `inf`).
pub(crate) trait Shown {
    fn shown(self) -> String;
}

impl Shown for i32 {
    fn shown(self) -> String {
        self.to_string()
    }
}

impl Shown for f64 {
    fn shown(self) -> String {
        // `Debug` is the shortest round-trip form and switches to an exponent outside
        // 1e-5..1e16; `Display` writes every digit of 1e300 or 5e-324.
        let text = format!("{self:?}");
        match text.strip_suffix(".0") {
            Some(whole) => whole.to_owned(),
            None => text,
        }
    }
}

fn check_values(r: &mut Report, v: &ScalarVariable, what: &str, n: usize) {
    match &v.ty {
        VariableType::Real {
            min,
            max,
            nominal,
            start,
            derivative,
            ..
        } => {
            check_finite(
                r,
                what,
                &[
                    ("min", *min),
                    ("max", *max),
                    ("nominal", *nominal),
                    ("start", *start),
                ],
            );
            check_range(r, what, *min, *max, *start);
            if let Some(d) = derivative {
                if *d == 0 || usize::try_from(*d).map_or(true, |d| d > n) {
                    r.error(format!("{what}: derivative {d} is out of range 1..={n}"));
                }
            }
        }
        VariableType::Integer {
            min, max, start, ..
        }
        | VariableType::Enumeration {
            min, max, start, ..
        } => check_range(r, what, *min, *max, *start),
        VariableType::Boolean { .. } | VariableType::String { .. } => {}
    }
}

/// A C identifier, as the standard requires of modelIdentifier (it prefixes the C functions
/// and names the binary).
fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{minimal_model, real, real_variable, rich_model};
    use crate::{BaseUnit, EnumerationItem, SimpleType, Unit};

    fn errors(md: &ModelDescription) -> Vec<String> {
        md.validate()
            .into_iter()
            .filter(Problem::is_error)
            .map(|p| p.message)
            .collect()
    }

    fn warnings(md: &ModelDescription) -> Vec<String> {
        md.validate()
            .into_iter()
            .filter(|p| p.severity == Severity::Warning)
            .map(|p| p.message)
            .collect()
    }

    /// Exactly one problem, of this severity, whose message contains every part.
    #[track_caller]
    fn assert_single(md: &ModelDescription, severity: Severity, parts: &[&str]) {
        let problems = md.validate();
        assert_eq!(problems.len(), 1, "{problems:#?}");
        assert_eq!(problems[0].severity, severity, "{problems:#?}");
        for part in parts {
            assert!(
                problems[0].message.contains(part),
                "{:?} lacks {part:?}",
                problems[0].message
            );
        }
    }

    fn set_real_start(v: &mut ScalarVariable, value: Option<f64>) {
        if let VariableType::Real { start, .. } = &mut v.ty {
            *start = value;
        }
    }

    #[test]
    fn rich_and_minimal_models_are_clean() {
        assert_eq!(rich_model().validate(), vec![]);
        assert_eq!(minimal_model().validate(), vec![]);
    }

    #[test]
    fn problem_displays_its_severity() {
        let p = Problem {
            severity: Severity::Error,
            kind: ProblemKind::General,
            message: "m".into(),
        };
        assert_eq!(p.to_string(), "error: m");
        assert!(p.is_error());
        let p = Problem {
            severity: Severity::Warning,
            kind: ProblemKind::Alias,
            message: "w".into(),
        };
        assert_eq!(p.to_string(), "warning: w");
        assert!(!p.is_error());
    }

    #[test]
    fn header_problems() {
        let mut md = minimal_model();
        md.fmi_version = "3.0".into();
        assert_single(&md, Severity::Error, &["fmiVersion", "3.0"]);

        let mut md = minimal_model();
        md.model_name.clear();
        assert_single(&md, Severity::Error, &["modelName"]);

        let mut md = minimal_model();
        md.guid.clear();
        assert_single(&md, Severity::Error, &["guid"]);

        let mut md = minimal_model();
        md.co_simulation = None;
        assert_single(&md, Severity::Error, &["CoSimulation", "ModelExchange"]);

        let mut md = minimal_model();
        md.co_simulation.as_mut().unwrap().model_identifier = "my-model".into();
        assert_single(&md, Severity::Error, &["modelIdentifier", "my-model"]);

        let mut md = minimal_model();
        md.generation_date_and_time = Some("2024-05-01 12:00:00".into());
        assert_single(
            &md,
            Severity::Error,
            &["generationDateAndTime", "2024-05-01 12:00:00"],
        );

        let mut md = minimal_model();
        md.variable_naming_convention = Some("nested".into());
        assert_single(
            &md,
            Severity::Error,
            &["variableNamingConvention", "nested"],
        );

        let mut md = minimal_model();
        md.description = Some("bell\u{7}".into());
        assert_single(&md, Severity::Error, &["description", "U+0007"]);
    }

    #[test]
    fn duplicate_names_are_errors_and_shared_value_references_are_alias_warnings() {
        let mut md = minimal_model();
        md.model_variables = vec![real_variable("a", 0), real_variable("a", 1)];
        assert_single(&md, Severity::Error, &["\"a\"", "1 and 2"]);

        let mut md = minimal_model();
        md.model_variables = vec![real_variable("a", 7), real_variable("b", 7)];
        assert_single(&md, Severity::Warning, &["\"a\"", "\"b\"", "7", "alias"]);
        assert_eq!(md.validate()[0].kind, ProblemKind::Alias);

        // The same value reference with different base types is not an alias.
        let mut md = rich_model();
        md.model_variables[4].value_reference = 3;
        assert_eq!(md.validate(), vec![]);
    }

    #[test]
    fn outputs_must_be_listed_once_and_only_outputs() {
        let mut md = rich_model();
        md.model_structure.outputs.remove(1);
        assert_single(&md, Severity::Warning, &["\"n\"", "index 5", "Outputs"]);

        let mut md = rich_model();
        let extra = md.model_structure.outputs[0].clone();
        md.model_structure.outputs.push(extra);
        assert_single(
            &md,
            Severity::Error,
            &["Outputs", "index 4", "more than once"],
        );

        let mut md = rich_model();
        md.model_structure.outputs[1].index = 3;
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("\"u\"") && m.contains("not an output")),
            "{e:?}"
        );
    }

    #[test]
    fn initial_unknowns_must_hold_calculated_outputs_and_calculated_parameters() {
        let mut md = rich_model();
        md.model_structure
            .initial_unknowns
            .retain(|u| u.index != 11);
        assert_single(
            &md,
            Severity::Warning,
            &["\"cp\"", "calculatedParameter", "InitialUnknowns"],
        );

        let mut md = rich_model();
        md.model_structure.initial_unknowns.retain(|u| u.index != 4);
        assert_single(
            &md,
            Severity::Warning,
            &["\"y\"", "output", "InitialUnknowns"],
        );

        let mut md = rich_model();
        md.model_structure.initial_unknowns.retain(|u| u.index != 7);
        assert_single(
            &md,
            Severity::Warning,
            &["\"der(x)\"", "state derivative", "InitialUnknowns"],
        );

        let mut md = rich_model();
        md.model_structure.initial_unknowns.push(Unknown {
            index: 3,
            dependencies: None,
            dependencies_kind: None,
        });
        let w = warnings(&md);
        assert!(
            w.iter()
                .any(|m| m.contains("\"u\"") && m.contains("not an unknown")),
            "{w:?}"
        );
        assert!(w.iter().any(|m| m.contains("not sorted")), "{w:?}");
        assert!(errors(&md).is_empty());
    }

    #[test]
    fn unknown_and_dependency_indices_must_be_in_range() {
        let mut md = rich_model();
        md.model_structure.initial_unknowns.push(Unknown {
            index: 13,
            dependencies: None,
            dependencies_kind: None,
        });
        assert_single(
            &md,
            Severity::Error,
            &["InitialUnknowns", "index 13", "1..=12"],
        );

        let mut md = rich_model();
        md.model_structure.outputs[0].index = 0;
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("Outputs") && m.contains("index 0")),
            "{e:?}"
        );

        let mut md = rich_model();
        md.model_structure.initial_unknowns[0].dependencies = Some(vec![2, 99]);
        assert_single(
            &md,
            Severity::Error,
            &["InitialUnknowns", "dependency 99", "1..=12"],
        );

        let mut md = rich_model();
        md.model_structure.outputs[0].dependencies_kind = Some(vec!["dependent".into()]);
        assert_single(
            &md,
            Severity::Error,
            &["2 dependencies but 1 dependenciesKind"],
        );

        let mut md = rich_model();
        md.model_structure.outputs[0].dependencies_kind =
            Some(vec!["dependent".into(), "sometimes".into()]);
        assert_single(&md, Severity::Error, &["\"sometimes\""]);

        let mut md = rich_model();
        md.model_structure.outputs[1].dependencies = None;
        md.model_structure.outputs[1].dependencies_kind = Some(vec![]);
        assert_single(
            &md,
            Severity::Error,
            &["dependenciesKind without dependencies"],
        );
    }

    #[test]
    fn derivatives_must_have_a_derivative_attribute_in_range() {
        let mut md = rich_model();
        md.model_structure.derivatives[0].index = 6;
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("\"x\"") && m.contains("no derivative attribute")),
            "{e:?}"
        );

        let mut md = rich_model();
        if let VariableType::Real { derivative, .. } = &mut md.model_variables[6].ty {
            *derivative = Some(40);
        }
        let e = errors(&md);
        assert!(e.iter().any(|m| m.contains("derivative 40")), "{e:?}");
    }

    #[test]
    fn input_start_and_initial_rules() {
        let mut md = rich_model();
        set_real_start(&mut md.model_variables[2], None);
        assert_single(
            &md,
            Severity::Warning,
            &["input", "\"u\"", "no start value"],
        );

        let mut md = rich_model();
        md.model_variables[2].initial = Some(Initial::Exact);
        assert_single(
            &md,
            Severity::Error,
            &[
                "\"u\"",
                "initial=\"exact\"",
                "input",
                "no initial attribute",
            ],
        );
    }

    #[test]
    fn start_value_rules_of_the_initial_table() {
        // initial=calculated must not have a start.
        let mut md = rich_model();
        set_real_start(&mut md.model_variables[3], Some(1.0));
        assert_single(
            &md,
            Severity::Error,
            &["\"y\"", "calculated", "must not have a start"],
        );

        // The default initial of an output is calculated too.
        let mut md = minimal_model();
        md.model_variables = vec![real(
            "o",
            0,
            Causality::Output,
            Variability::Continuous,
            None,
            Some(1.0),
        )];
        md.model_structure =
            crate::ModelStructure::derive(&md.model_variables, |_| Some(vec![]), |_| None);
        assert_single(
            &md,
            Severity::Error,
            &["\"o\"", "calculated\" (default)", "must not have a start"],
        );

        // A parameter needs a start, also with initial exact by default.
        let mut md = rich_model();
        set_real_start(&mut md.model_variables[1], None);
        assert_single(
            &md,
            Severity::Error,
            &["\"k\"", "initial=\"exact\"", "no start value"],
        );
        let mut md = rich_model();
        if let VariableType::Integer { start, .. } = &mut md.model_variables[11].ty {
            *start = None;
        }
        assert_single(
            &md,
            Severity::Error,
            &["\"count\"", "exact\" (default)", "no start value"],
        );

        // approx needs a start as well.
        let mut md = rich_model();
        md.model_variables[3].initial = Some(Initial::Approx);
        assert_single(&md, Severity::Error, &["\"y\"", "approx", "no start value"]);

        // A parameter allows only initial exact.
        let mut md = rich_model();
        md.model_variables[1].initial = Some(Initial::Approx);
        assert_single(
            &md,
            Severity::Error,
            &[
                "\"k\"",
                "initial=\"approx\"",
                "parameter",
                "allowed: initial exact",
            ],
        );

        // A constant needs a start.
        let mut md = minimal_model();
        md.model_variables = vec![real(
            "c",
            0,
            Causality::Local,
            Variability::Constant,
            None,
            None,
        )];
        assert_single(&md, Severity::Error, &["\"c\"", "no start value"]);

        // The independent variable has no start.
        let mut md = rich_model();
        set_real_start(&mut md.model_variables[0], Some(0.0));
        assert_single(
            &md,
            Severity::Error,
            &["\"time\"", "independent", "must not have a start"],
        );
    }

    #[test]
    fn illegal_causality_variability_combinations() {
        let mut md = rich_model();
        md.model_variables[1].variability = Variability::Continuous;
        let e = errors(&md);
        assert!(
            e.iter().any(|m| m.contains("\"k\"")
                && m.contains("causality=\"parameter\" with variability=\"continuous\"")),
            "{e:?}"
        );

        let mut md = minimal_model();
        md.model_variables = vec![
            real(
                "t1",
                0,
                Causality::Independent,
                Variability::Continuous,
                None,
                None,
            ),
            real(
                "t2",
                1,
                Causality::Independent,
                Variability::Continuous,
                None,
                None,
            ),
        ];
        assert_single(&md, Severity::Error, &["2 variables", "independent"]);
    }

    #[test]
    fn non_real_continuous_is_an_error() {
        let mut md = rich_model();
        md.model_variables[4].variability = Variability::Continuous;
        assert_single(&md, Severity::Error, &["\"n\"", "Integer", "continuous"]);

        let mut md = rich_model();
        md.model_variables[0].ty = VariableType::Integer {
            declared_type: None,
            min: None,
            max: None,
            start: None,
        };
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("\"time\"") && m.contains("must be of type Real")),
            "{e:?}"
        );
    }

    #[test]
    fn units_must_be_defined() {
        let mut md = rich_model();
        if let VariableType::Real { unit, .. } = &mut md.model_variables[3].ty {
            *unit = Some("furlong".into());
        }
        assert_single(
            &md,
            Severity::Error,
            &["\"y\"", "unit \"furlong\"", "UnitDefinitions"],
        );

        // A unit inherited from the declared type counts too.
        let mut md = rich_model();
        md.unit_definitions.retain(|u| u.name != "N.m/rad");
        if let VariableType::Real { unit, .. } = &mut md.model_variables[1].ty {
            *unit = None;
        }
        let e = errors(&md);
        assert_eq!(e.len(), 2, "{e:?}");
        assert!(e
            .iter()
            .any(|m| m.contains("SimpleType \"Stiffness\"") && m.contains("N.m/rad")));
        assert!(e
            .iter()
            .any(|m| m.contains("variable \"k\"") && m.contains("N.m/rad")));

        let mut md = rich_model();
        if let VariableType::Real { display_unit, .. } = &mut md.model_variables[1].ty {
            *display_unit = Some("kN.m/rad".into());
        }
        assert_single(
            &md,
            Severity::Warning,
            &["\"k\"", "displayUnit \"kN.m/rad\""],
        );
    }

    #[test]
    fn enumeration_declared_type_must_exist_and_be_an_enumeration() {
        let mut md = rich_model();
        if let VariableType::Enumeration { declared_type, .. } = &mut md.model_variables[7].ty {
            *declared_type = "Modes".into();
        }
        assert_single(
            &md,
            Severity::Error,
            &["\"mode\"", "declaredType \"Modes\"", "not defined"],
        );

        let mut md = rich_model();
        if let VariableType::Enumeration { declared_type, .. } = &mut md.model_variables[7].ty {
            *declared_type = "Count".into();
        }
        assert_single(
            &md,
            Severity::Error,
            &["\"mode\"", "\"Count\"", "Integer type", "Enumeration"],
        );

        let mut md = rich_model();
        if let VariableType::Enumeration { start, max, .. } = &mut md.model_variables[7].ty {
            *start = Some(4);
            *max = None;
        }
        assert_single(&md, Severity::Error, &["\"mode\"", "start 4", "Item"]);
    }

    #[test]
    fn value_ranges_and_finite_numbers() {
        let mut md = rich_model();
        if let VariableType::Integer { start, .. } = &mut md.model_variables[11].ty {
            *start = Some(11);
        }
        assert_single(&md, Severity::Error, &["\"count\"", "start 11", "[0, 10]"]);

        let mut md = rich_model();
        if let VariableType::Real { min, .. } = &mut md.model_variables[1].ty {
            *min = Some(2e6);
        }
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("min 2000000 is greater than max 1000000")),
            "{e:?}"
        );

        let mut md = rich_model();
        set_real_start(&mut md.model_variables[2], Some(f64::NAN));
        assert_single(&md, Severity::Error, &["\"u\"", "start is NaN"]);

        let mut md = rich_model();
        md.default_experiment.as_mut().unwrap().step_size = Some(0.0);
        assert_single(&md, Severity::Error, &["DefaultExperiment", "stepSize"]);

        let mut md = rich_model();
        md.default_experiment.as_mut().unwrap().stop_time = Some(-1.0);
        assert_single(&md, Severity::Error, &["stopTime -1 is before startTime 0"]);
    }

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(1e300.shown(), "1e300");
        assert_eq!(5e-324.shown(), "5e-324");
        assert_eq!((-1e300).shown(), "-1e300");
        assert_eq!(2e6.shown(), "2000000");
        assert_eq!(0.5.shown(), "0.5");
        assert_eq!((-0.0).shown(), "-0");
        assert_eq!(f64::NAN.shown(), "NaN");
        assert_eq!(f64::INFINITY.shown(), "inf");
        assert_eq!(0.1.shown().parse::<f64>().unwrap(), 0.1);

        let mut md = rich_model();
        if let VariableType::Real { min, max, .. } = &mut md.model_variables[1].ty {
            *min = Some(1e300);
            *max = Some(5e-324);
        }
        set_real_start(&mut md.model_variables[1], None);
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("min 1e300 is greater than max 5e-324")),
            "{e:?}"
        );
        assert!(e.iter().all(|m| m.len() < 200), "{e:?}");

        let mut md = rich_model();
        let de = md.default_experiment.as_mut().unwrap();
        de.start_time = Some(1e300);
        de.stop_time = Some(-1e300);
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("stopTime -1e300 is before startTime 1e300")),
            "{e:?}"
        );
    }

    #[test]
    fn definitions_must_be_unique_and_sound() {
        let mut md = rich_model();
        md.unit_definitions.push(Unit {
            name: "deg".into(),
            base_unit: Some(BaseUnit {
                factor: 0.0,
                ..BaseUnit::default()
            }),
        });
        let e = errors(&md);
        assert_eq!(e.len(), 2, "{e:?}");
        assert!(e
            .iter()
            .any(|m| m.contains("Unit \"deg\" is defined more than once")));
        assert!(e.iter().any(|m| m.contains("factor 0")));

        let mut md = rich_model();
        md.type_definitions.push(SimpleType {
            name: "Empty".into(),
            description: None,
            kind: SimpleTypeKind::Enumeration {
                quantity: None,
                items: vec![],
            },
        });
        assert_single(
            &md,
            Severity::Error,
            &["SimpleType \"Empty\"", "at least one Item"],
        );

        let mut md = rich_model();
        if let SimpleTypeKind::Enumeration { items, .. } = &mut md.type_definitions[4].kind {
            items.push(EnumerationItem {
                name: "off".into(),
                value: 3,
                description: None,
            });
        }
        let e = errors(&md);
        assert!(e.iter().any(|m| m.contains("Item name \"off\"")), "{e:?}");
        assert!(e.iter().any(|m| m.contains("Item value 3")), "{e:?}");

        let mut md = rich_model();
        let first = md.type_definitions[0].clone();
        md.type_definitions.push(first);
        assert_single(
            &md,
            Severity::Error,
            &["SimpleType \"Stiffness\" is defined more than once"],
        );

        let mut md = rich_model();
        let first = md.log_categories[0].clone();
        md.log_categories.push(first);
        assert_single(&md, Severity::Error, &["log category \"logAll\""]);
    }
}
