//! The typed pass over an SSD: the root, the default experiment, the system with its
//! components, connectors and connections, and the checks of connections against the
//! components.

use xml_base::xs::parse_double;
use xml_base::Element;

use super::doc::{parse, qualified, Doc, SsvLoader};
use super::parameters::read_binding;
use super::{Ignored, Locations};
use crate::{
    Component, Connection, Connector, ConnectorKind, ConnectorType, DefaultExperiment,
    Implementation, LinearTransformation, Refusal, SspError, System, SystemStructureDescription,
    FMU_TYPE, NS_OSP, NS_SSC, NS_SSD, OSP_ANNOTATION_TYPE,
};

/// Reads an SSD text; `load_ssv` reads the `.ssv` files of `source` bindings.
pub(super) fn read_ssd(
    xml: &str,
    file: &str,
    load_ssv: &mut SsvLoader<'_>,
    ignored: &mut Vec<Ignored>,
    locations: &mut Locations,
) -> Result<SystemStructureDescription, SspError> {
    let root = parse(xml, file)?;
    let mut doc = Doc {
        file: file.to_owned(),
        ignored,
        locations,
    };
    doc.locations.root = Some(doc.location(&root));
    if !root.is(NS_SSD, "SystemStructureDescription") {
        return doc.invalid(
            &root,
            format!("the root element is not ssd:SystemStructureDescription (namespace {NS_SSD})"),
        );
    }
    let name = doc.name(&root, "name")?.to_owned();
    let version = doc.req(&root, "version")?.to_owned();
    doc.once(
        &root,
        &[
            (NS_SSD, "System"),
            (NS_SSD, "Enumerations"),
            (NS_SSD, "Units"),
            (NS_SSD, "DefaultExperiment"),
            (NS_SSD, "Annotations"),
        ],
    )?;
    let mut system = None;
    let mut default_experiment = None;
    for child in &root.children {
        match qualified(child) {
            (Some(NS_SSD), "System") if system.is_none() => {
                system = Some(read_system(&mut doc, child, load_ssv)?)
            }
            (Some(NS_SSD), "DefaultExperiment") if default_experiment.is_none() => {
                doc.locations.default_experiment = Some(doc.location(child));
                default_experiment = Some(read_default_experiment(&mut doc, child)?)
            }
            (Some(NS_SSD), "Units") => doc.ignore(
                child,
                "unit definitions (unit conversions are refused where they would apply)",
            ),
            (Some(NS_SSD), "Enumerations") => doc.ignore(
                child,
                "enumeration definitions (Enumeration connectors are refused)",
            ),
            (Some(NS_SSD), "Annotations") => doc.ignore_annotations(child),
            _ => return doc.unexpected(&root, child),
        }
    }
    let Some(system) = system else {
        return doc.invalid(&root, "the system structure description has no ssd:System");
    };
    check_connections(&mut doc, &root, &system)?;
    Ok(SystemStructureDescription {
        name,
        version,
        system,
        default_experiment,
    })
}

fn read_default_experiment(doc: &mut Doc<'_>, el: &Element) -> Result<DefaultExperiment, SspError> {
    let mut de = DefaultExperiment {
        start_time: doc.f64_attr(el, "startTime")?,
        stop_time: doc.f64_attr(el, "stopTime")?,
        base_step_size: None,
    };
    doc.once(el, &[(NS_SSD, "Annotations")])?;
    // The line of the first algorithm: one sets the step, a second would silently replace it.
    let mut first_algorithm: Option<usize> = None;
    for child in &el.children {
        if !child.is(NS_SSD, "Annotations") {
            return doc.unexpected(el, child);
        }
        for annotation in &child.children {
            if !annotation.is(NS_SSC, "Annotation") {
                return doc.unexpected(child, annotation);
            }
            if annotation.attribute("type") != Some(OSP_ANNOTATION_TYPE) {
                let what = format!(
                    "annotation of type {:?}",
                    annotation.attribute("type").unwrap_or_default()
                );
                doc.ignore(annotation, what);
                continue;
            }
            for item in &annotation.children {
                if !item.is(NS_OSP, "Algorithm") {
                    doc.ignore(
                        item,
                        "Open Simulation Platform annotation other than osp:Algorithm",
                    );
                    continue;
                }
                for algorithm in &item.children {
                    if !algorithm.is(NS_OSP, "FixedStepAlgorithm") {
                        return doc.invalid(
                            algorithm,
                            "unknown Open Simulation Platform algorithm (only osp:FixedStepAlgorithm)",
                        );
                    }
                    if let Some(first) = first_algorithm {
                        return doc.second(item, algorithm, first);
                    }
                    first_algorithm = Some(algorithm.line);
                    let step = doc.req(algorithm, "baseStepSize")?;
                    let step = parse_double(step)
                        .filter(|h| h.is_finite() && *h > 0.0)
                        .ok_or_else(|| {
                            doc.invalid_value(
                                algorithm,
                                "baseStepSize",
                                step,
                                "a positive xs:double",
                            )
                        })?;
                    de.base_step_size = Some(step);
                    if algorithm.attribute("numWorkerThreads").is_some() {
                        doc.ignore(algorithm, "numWorkerThreads (a matter of the engine)");
                    }
                }
            }
        }
    }
    Ok(de)
}

fn read_system(
    doc: &mut Doc<'_>,
    el: &Element,
    load_ssv: &mut SsvLoader<'_>,
) -> Result<System, SspError> {
    doc.once(
        el,
        &[
            (NS_SSD, "Connectors"),
            (NS_SSD, "ElementGeometry"),
            (NS_SSD, "ParameterBindings"),
            (NS_SSD, "Elements"),
            (NS_SSD, "Connections"),
            (NS_SSD, "SignalDictionaries"),
            (NS_SSD, "SystemGeometry"),
            (NS_SSD, "GraphicalElements"),
            (NS_SSD, "Annotations"),
        ],
    )?;
    let mut system = System {
        name: doc.name(el, "name")?.to_owned(),
        description: el.attribute("description").map(str::to_owned),
        components: Vec::new(),
        connections: Vec::new(),
    };
    for child in &el.children {
        match qualified(child) {
            (Some(NS_SSD), "Connectors") => return doc.refuse(child, Refusal::SystemConnectors),
            (Some(NS_SSD), "ParameterBindings") => {
                return doc.refuse(child, Refusal::SystemParameterBindings)
            }
            (Some(NS_SSD), "SignalDictionaries") => {
                return doc.refuse(child, Refusal::SignalDictionary)
            }
            (Some(NS_SSD), "Elements") => {
                for e in &child.children {
                    match qualified(e) {
                        (Some(NS_SSD), "Component") => {
                            let c = read_component(doc, e, load_ssv)?;
                            if system.component(&c.name).is_some() {
                                return doc
                                    .invalid(e, format!("a second element named {:?}", c.name));
                            }
                            system.components.push(c);
                        }
                        (Some(NS_SSD), "System") => return doc.refuse(e, Refusal::NestedSystem),
                        (Some(NS_SSD), "SignalDictionaryReference") => {
                            return doc.refuse(e, Refusal::SignalDictionary)
                        }
                        _ => return doc.unexpected(child, e),
                    }
                }
            }
            (Some(NS_SSD), "Connections") => {
                for c in &child.children {
                    if !c.is(NS_SSD, "Connection") {
                        return doc.unexpected(child, c);
                    }
                    system.connections.push(read_connection(doc, c)?);
                    let at = doc.location(c);
                    doc.locations.connections.push(at);
                }
            }
            (Some(NS_SSD), "ElementGeometry") | (Some(NS_SSD), "SystemGeometry") => {
                doc.ignore(child, "geometry")
            }
            (Some(NS_SSD), "GraphicalElements") => doc.ignore(child, "graphical elements"),
            (Some(NS_SSD), "Annotations") => doc.ignore_annotations(child),
            _ => return doc.unexpected(el, child),
        }
    }
    Ok(system)
}

fn read_component(
    doc: &mut Doc<'_>,
    el: &Element,
    load_ssv: &mut SsvLoader<'_>,
) -> Result<Component, SspError> {
    let name = doc.name(el, "name")?.to_owned();
    let source = doc.req(el, "source")?.to_owned();
    let component_type = el.attribute("type").unwrap_or(FMU_TYPE).to_owned();
    if component_type != FMU_TYPE {
        return doc.refuse(el, Refusal::ComponentType(component_type));
    }
    let implementation = match el.attribute("implementation") {
        None => None,
        Some("any") => Some(Implementation::Any),
        Some("CoSimulation") => Some(Implementation::CoSimulation),
        Some("ModelExchange") => {
            return doc.refuse(el, Refusal::Implementation("ModelExchange".to_owned()))
        }
        Some(other) => {
            return Err(doc.invalid_value(
                el,
                "implementation",
                other,
                "any, CoSimulation or ModelExchange",
            ))
        }
    };
    let mut component = Component {
        name,
        source,
        component_type,
        implementation,
        connectors: Vec::new(),
        parameter_bindings: Vec::new(),
    };
    doc.once(
        el,
        &[
            (NS_SSD, "Connectors"),
            (NS_SSD, "ElementGeometry"),
            (NS_SSD, "ParameterBindings"),
            (NS_SSD, "Annotations"),
        ],
    )?;
    let at = doc.location(el);
    doc.locations.components.push(at);
    doc.locations.connectors.push(Vec::new());
    doc.locations.bindings.push(Vec::new());
    doc.locations.parameters.push(Vec::new());
    for child in &el.children {
        match qualified(child) {
            (Some(NS_SSD), "Connectors") => {
                for c in &child.children {
                    if !c.is(NS_SSD, "Connector") {
                        return doc.unexpected(child, c);
                    }
                    let connector = read_connector(doc, c)?;
                    if component.connector(&connector.name).is_some() {
                        return doc
                            .invalid(c, format!("a second connector named {:?}", connector.name));
                    }
                    component.connectors.push(connector);
                    let at = doc.location(c);
                    if let Some(list) = doc.locations.connectors.last_mut() {
                        list.push(at);
                    }
                }
            }
            (Some(NS_SSD), "ParameterBindings") => {
                for b in &child.children {
                    if !b.is(NS_SSD, "ParameterBinding") {
                        return doc.unexpected(child, b);
                    }
                    let at = doc.location(b);
                    if let Some(list) = doc.locations.bindings.last_mut() {
                        list.push(at);
                    }
                    if let Some(list) = doc.locations.parameters.last_mut() {
                        list.push(Vec::new());
                    }
                    let binding = read_binding(doc, b, load_ssv)?;
                    component.parameter_bindings.push(binding);
                }
            }
            (Some(NS_SSD), "ElementGeometry") => doc.ignore(child, "geometry"),
            (Some(NS_SSD), "Annotations") => doc.ignore_annotations(child),
            _ => return doc.unexpected(el, child),
        }
    }
    Ok(component)
}

fn read_connector(doc: &mut Doc<'_>, el: &Element) -> Result<Connector, SspError> {
    let name = doc.name(el, "name")?.to_owned();
    doc.once(
        el,
        &[(NS_SSD, "ConnectorGeometry"), (NS_SSD, "Annotations")],
    )?;
    let kind_text = doc.req(el, "kind")?;
    let kind = ConnectorKind::parse(kind_text).ok_or_else(|| {
        doc.invalid_value(
            el,
            "kind",
            kind_text,
            "input, output, inout, parameter or calculatedParameter",
        )
    })?;
    let mut connector_type: Option<ConnectorType> = None;
    for child in &el.children {
        let ty = match qualified(child) {
            (Some(NS_SSC), "Real") => ConnectorType::Real {
                unit: child.attribute("unit").map(str::to_owned),
            },
            (Some(NS_SSC), "Integer") => ConnectorType::Integer,
            (Some(NS_SSC), "Boolean") => ConnectorType::Boolean,
            (Some(NS_SSC), "String") => ConnectorType::String,
            (Some(NS_SSC), "Enumeration") => return doc.refuse(child, Refusal::Enumeration),
            (Some(NS_SSC), "Binary") => return doc.refuse(child, Refusal::Binary),
            (Some(NS_SSD), "ConnectorGeometry") => {
                doc.ignore(child, "geometry");
                continue;
            }
            (Some(NS_SSD), "Annotations") => {
                doc.ignore_annotations(child);
                continue;
            }
            _ => return doc.unexpected(el, child),
        };
        if connector_type.is_some() {
            return doc.invalid(child, "a second type element of the connector");
        }
        connector_type = Some(ty);
    }
    Ok(Connector {
        name,
        kind,
        connector_type,
    })
}

/// A connection as read, with the line of its element kept for the checks against the
/// components.
fn read_connection(doc: &mut Doc<'_>, el: &Element) -> Result<Connection, SspError> {
    if el.attribute("startElement").is_none() || el.attribute("endElement").is_none() {
        return doc.refuse(el, Refusal::SystemConnection);
    }
    let mut connection = Connection {
        start_element: doc.name(el, "startElement")?.to_owned(),
        start_connector: doc.name(el, "startConnector")?.to_owned(),
        end_element: doc.name(el, "endElement")?.to_owned(),
        end_connector: doc.name(el, "endConnector")?.to_owned(),
        transformation: None,
        suppress_unit_conversion: doc
            .bool_attr(el, "suppressUnitConversion")?
            .unwrap_or(false),
    };
    doc.once(
        el,
        &[
            (NS_SSC, "LinearTransformation"),
            (NS_SSD, "ConnectionGeometry"),
            (NS_SSD, "Annotations"),
        ],
    )?;
    for child in &el.children {
        match qualified(child) {
            (Some(NS_SSC), "LinearTransformation") if connection.transformation.is_none() => {
                connection.transformation = Some(LinearTransformation {
                    factor: doc.f64_attr(child, "factor")?.unwrap_or(1.0),
                    offset: doc.f64_attr(child, "offset")?.unwrap_or(0.0),
                });
            }
            (Some(NS_SSC), name) if name.ends_with("Transformation") => {
                return doc.refuse(child, Refusal::Transformation(child.name.clone()))
            }
            (Some(NS_SSD), "ConnectionGeometry") => doc.ignore(child, "geometry"),
            (Some(NS_SSD), "Annotations") => doc.ignore_annotations(child),
            _ => return doc.unexpected(el, child),
        }
    }
    Ok(connection)
}

/// Every connection joins declared connectors of components; the units of its ends are
/// listed where no conversion is needed or asked for (a conversion itself is the caller's to
/// refuse, [`System::unit_conversion`]).
fn check_connections(doc: &mut Doc<'_>, root: &Element, system: &System) -> Result<(), SspError> {
    // The connection elements, in the order of `system.connections`.
    let elements: Vec<&Element> = root
        .children
        .iter()
        .filter(|c| c.is(NS_SSD, "System"))
        .take(1)
        .flat_map(|s| s.children.iter().filter(|c| c.is(NS_SSD, "Connections")))
        .flat_map(|c| c.children.iter())
        .collect();
    for (connection, el) in system.connections.iter().zip(elements) {
        let mut ends = Vec::new();
        for (element, connector) in [
            (&connection.start_element, &connection.start_connector),
            (&connection.end_element, &connection.end_connector),
        ] {
            let Some(component) = system.component(element) else {
                return doc.refuse(el, Refusal::UndeclaredElement(element.clone()));
            };
            let Some(c) = component.connector(connector) else {
                return doc.refuse(
                    el,
                    Refusal::UndeclaredConnector {
                        element: element.clone(),
                        connector: connector.clone(),
                    },
                );
            };
            ends.push(c);
        }
        let unit = |c: &Connector| match &c.connector_type {
            Some(ConnectorType::Real { unit }) => unit.clone(),
            _ => None,
        };
        match (unit(ends[0]), unit(ends[1])) {
            // A conversion: refused by the caller (`System::unit_conversion`).
            (Some(a), Some(b)) if a != b && !connection.suppress_unit_conversion => {}
            (Some(a), Some(b)) if a != b => doc.ignore(
                el,
                format!(
                    "units {a:?} and {b:?} (suppressUnitConversion: the value passes unconverted)"
                ),
            ),
            (Some(a), Some(_)) => doc.ignore(
                el,
                format!("unit {a:?} on both ends (no conversion needed)"),
            ),
            (Some(a), None) | (None, Some(a)) => doc.ignore(
                el,
                format!("unit {a:?} on one end only (no conversion is made)"),
            ),
            (None, None) => {}
        }
    }
    Ok(())
}
