//! FMI 3.0's schema as the shape check's tables: which attributes and children each element
//! has, and which children it may have once. The walker is FMI 2.0's ([`crate::shape`]).

use crate::shape::{leaf, many, once, Spec, ANNOTATIONS, LOG_CATEGORIES, UNIT_DEFINITIONS};

pub(super) static ROOT: Spec = Spec {
    attributes: Some(&[
        "fmiVersion",
        "modelName",
        "instantiationToken",
        "description",
        "author",
        "version",
        "copyright",
        "license",
        "generationTool",
        "generationDateAndTime",
        "variableNamingConvention",
    ]),
    children: Some(&[
        once("ModelExchange", &INTERFACE),
        once("CoSimulation", &INTERFACE),
        once("ScheduledExecution", &INTERFACE),
        once("UnitDefinitions", &UNIT_DEFINITIONS),
        once("TypeDefinitions", &TYPE_DEFINITIONS),
        once("LogCategories", &LOG_CATEGORIES),
        once("DefaultExperiment", &DEFAULT_EXPERIMENT),
        once("Annotations", &ANNOTATIONS),
        once("ModelVariables", &MODEL_VARIABLES),
        once("ModelStructure", &MODEL_STRUCTURE),
    ]),
};

/// The three interface elements share their attributes but for a few; the union is listed
/// (an attribute of ModelExchange on CoSimulation is not worth a warning of its own).
static INTERFACE: Spec = leaf(&[
    "modelIdentifier",
    "needsExecutionTool",
    "canBeInstantiatedOnlyOncePerProcess",
    "canGetAndSetFMUState",
    "canSerializeFMUState",
    "providesDirectionalDerivatives",
    "providesAdjointDerivatives",
    "providesPerElementDependencies",
    "needsCompletedIntegratorStep",
    "providesEvaluateDiscreteStates",
    "canHandleVariableCommunicationStepSize",
    "maxOutputDerivativeOrder",
    "providesIntermediateUpdate",
    "mightReturnEarlyFromDoStep",
    "canReturnEarlyAfterIntermediateUpdate",
    "fixedInternalStepSize",
    "recommendedIntermediateInputSmoothness",
    "hasEventMode",
]);

static DEFAULT_EXPERIMENT: Spec = Spec {
    attributes: Some(&["startTime", "stopTime", "tolerance", "stepSize"]),
    children: Some(&[once("Annotations", &ANNOTATIONS)]),
};

/// TypeDefinitions: the enumeration's items are checked, the other types' attributes are
/// not read and so not checked.
static TYPE_DEFINITIONS: Spec = Spec {
    attributes: Some(&[]),
    children: Some(&[
        many("Float32Type", &ANY),
        many("Float64Type", &ANY),
        many("Int8Type", &ANY),
        many("UInt8Type", &ANY),
        many("Int16Type", &ANY),
        many("UInt16Type", &ANY),
        many("Int32Type", &ANY),
        many("UInt32Type", &ANY),
        many("Int64Type", &ANY),
        many("UInt64Type", &ANY),
        many("BooleanType", &ANY),
        many("StringType", &ANY),
        many("BinaryType", &ANY),
        many("EnumerationType", &ENUMERATION_TYPE),
        many("ClockType", &ANY),
    ]),
};

static ANY: Spec = Spec {
    attributes: None,
    children: None,
};

static ENUMERATION_TYPE: Spec = Spec {
    attributes: Some(&["name", "description", "quantity"]),
    children: Some(&[many("Item", &ITEM), once("Annotations", &ANNOTATIONS)]),
};

static MODEL_VARIABLES: Spec = Spec {
    attributes: Some(&[]),
    children: Some(&[
        many("Float32", &VARIABLE),
        many("Float64", &VARIABLE),
        many("Int8", &VARIABLE),
        many("UInt8", &VARIABLE),
        many("Int16", &VARIABLE),
        many("UInt16", &VARIABLE),
        many("Int32", &VARIABLE),
        many("UInt32", &VARIABLE),
        many("Int64", &VARIABLE),
        many("UInt64", &VARIABLE),
        many("Boolean", &VARIABLE),
        many("String", &VARIABLE),
        many("Binary", &VARIABLE),
        many("Enumeration", &VARIABLE),
        many("Clock", &VARIABLE),
    ]),
};

/// All variable elements, with the union of their attributes.
static VARIABLE: Spec = Spec {
    attributes: Some(&[
        "name",
        "valueReference",
        "description",
        "causality",
        "variability",
        "canHandleMultipleSetPerTimeInstant",
        "clocks",
        "intermediateUpdate",
        "previous",
        "declaredType",
        "initial",
        "start",
        "quantity",
        "unit",
        "displayUnit",
        "relativeQuantity",
        "unbounded",
        "min",
        "max",
        "nominal",
        "derivative",
        "reinit",
        "mimeType",
        "maxSize",
        "canBeDeactivated",
        "priority",
        "intervalVariability",
        "intervalDecimal",
        "shiftDecimal",
        "supportsFraction",
        "resolution",
        "intervalCounter",
        "shiftCounter",
    ]),
    children: Some(&[
        many("Dimension", &DIMENSION),
        many("Start", &START),
        many("Alias", &ANY),
        once("Annotations", &ANNOTATIONS),
    ]),
};

static MODEL_STRUCTURE: Spec = Spec {
    attributes: Some(&[]),
    children: Some(&[
        many("Output", &UNKNOWN),
        many("ContinuousStateDerivative", &UNKNOWN),
        many("ClockedState", &UNKNOWN),
        many("InitialUnknown", &UNKNOWN),
        many("EventIndicator", &UNKNOWN),
    ]),
};

static UNKNOWN: Spec = leaf(&[
    "valueReference",
    "dependencies",
    "dependenciesKind",
    "annotations",
]);

static ITEM: Spec = leaf(&["name", "value", "description"]);

static DIMENSION: Spec = leaf(&["start", "valueReference"]);

static START: Spec = leaf(&["value"]);
