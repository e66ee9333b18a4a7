//! The shape of SSP 1.0 documents (SystemStructure.ssd and .ssv files):
//! which elements of the SSP namespaces may appear inside which, with
//! which attributes. A reader that skipped what it did not know would turn
//! a misspelling (`<ssd:Conection>`, `endElemnt=`) into a dropped
//! connection and a system that runs with an input at 0; here every
//! element and unprefixed attribute of the SSP namespaces must be one the
//! standard defines in that place, and foreign elements are allowed only
//! where the standard allows extensions, inside `<ssc:Annotation>`.
//!
//! The table follows the SSP 1.0 schemas (SystemStructureDescription,
//! SystemStructureCommon, SystemStructureParameterValues); it checks the
//! nesting and the attribute names, not the order or the counts (the
//! reader checks what it uses).

use fmi2::xml::Element;

const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
const SSM: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterMapping";
const SSB: &str = "http://ssp-standard.org/SSP1/SystemStructureSignalDictionary";

/// The short name of an SSP namespace, for messages and the table.
fn short(ns: &str) -> Option<&'static str> {
    match ns {
        SSD => Some("ssd"),
        SSC => Some("ssc"),
        SSV => Some("ssv"),
        SSM => Some("ssm"),
        SSB => Some("ssb"),
        _ => None,
    }
}

const TOP: &[&str] = &["id", "description"];
const GEOMETRY: &[&str] = &["x1", "y1", "x2", "y2"];
/// The attributes of a document's root element (ATopLevelMetaData and
/// the version and name every SSP document carries).
const DOCUMENT: &[&str] = &[
    "version",
    "name",
    "generationTool",
    "generationDateAndTime",
    "author",
    "fileversion",
    "copyright",
    "license",
];
const TYPES: &[&str] = &[
    "ssc:Real",
    "ssc:Integer",
    "ssc:Boolean",
    "ssc:String",
    "ssc:Enumeration",
    "ssc:Binary",
];

/// `(element, its attributes beyond id and description, its children)`,
/// elements as `short:Local`. A child list of `["*"]` takes anything
/// (annotation content).
const TABLE: &[(&str, &[&str], &[&str])] = &[
    (
        "ssd:SystemStructureDescription",
        DOCUMENT,
        &[
            "ssd:System",
            "ssd:Enumerations",
            "ssd:Units",
            "ssd:DefaultExperiment",
            "ssd:Annotations",
        ],
    ),
    (
        "ssd:System",
        &["name"],
        &[
            "ssd:Connectors",
            "ssd:ElementGeometry",
            "ssd:ParameterBindings",
            "ssd:Elements",
            "ssd:Connections",
            "ssd:SignalDictionaries",
            "ssd:SystemGeometry",
            "ssd:GraphicalElements",
            "ssd:Annotations",
        ],
    ),
    ("ssd:Connectors", &[], &["ssd:Connector"]),
    (
        "ssd:Connector",
        &["name", "kind"],
        &[
            "ssc:Real",
            "ssc:Integer",
            "ssc:Boolean",
            "ssc:String",
            "ssc:Enumeration",
            "ssc:Binary",
            "ssd:ConnectorGeometry",
            "ssd:Annotations",
        ],
    ),
    ("ssd:ConnectorGeometry", &["x", "y"], &[]),
    (
        "ssd:ElementGeometry",
        &[
            "x1",
            "y1",
            "x2",
            "y2",
            "rotation",
            "iconSource",
            "iconRotation",
            "iconFlip",
            "iconFixedAspectRatio",
        ],
        &[],
    ),
    ("ssd:SystemGeometry", GEOMETRY, &[]),
    ("ssd:GraphicalElements", &[], &["ssd:Note"]),
    ("ssd:Note", &["x1", "y1", "x2", "y2", "text"], &[]),
    (
        "ssd:Elements",
        &[],
        &[
            "ssd:Component",
            "ssd:System",
            "ssd:SignalDictionaryReference",
        ],
    ),
    (
        "ssd:Component",
        &["name", "type", "source", "implementation"],
        &[
            "ssd:Connectors",
            "ssd:ElementGeometry",
            "ssd:ParameterBindings",
            "ssd:Annotations",
        ],
    ),
    (
        "ssd:SignalDictionaryReference",
        &["name", "dictionary"],
        &["ssd:Connectors", "ssd:ElementGeometry", "ssd:Annotations"],
    ),
    ("ssd:SignalDictionaries", &[], &["ssd:SignalDictionary"]),
    ("ssd:SignalDictionary", &["name", "type", "source"], &["*"]),
    ("ssd:ParameterBindings", &[], &["ssd:ParameterBinding"]),
    (
        "ssd:ParameterBinding",
        &["type", "source", "sourceBase", "prefix"],
        &[
            "ssd:ParameterValues",
            "ssd:ParameterMapping",
            "ssd:Annotations",
        ],
    ),
    ("ssd:ParameterValues", &[], &["ssv:ParameterSet"]),
    (
        "ssd:ParameterMapping",
        &["type", "source", "sourceBase"],
        &["*"],
    ),
    ("ssd:Connections", &[], &["ssd:Connection"]),
    (
        "ssd:Connection",
        &[
            "startElement",
            "startConnector",
            "endElement",
            "endConnector",
            "suppressUnitConversion",
        ],
        &[
            "ssc:LinearTransformation",
            "ssc:BooleanMappingTransformation",
            "ssc:IntegerMappingTransformation",
            "ssc:EnumerationMappingTransformation",
            "ssd:ConnectionGeometry",
            "ssd:Annotations",
        ],
    ),
    ("ssd:ConnectionGeometry", &["pointsX", "pointsY"], &[]),
    (
        "ssd:DefaultExperiment",
        &["startTime", "stopTime"],
        &["ssd:Annotations"],
    ),
    ("ssd:Annotations", &[], &["ssc:Annotation"]),
    ("ssd:Enumerations", &[], &["ssc:Enumeration"]),
    ("ssd:Units", &[], &["ssc:Unit"]),
    ("ssc:Annotation", &["type"], &["*"]),
    ("ssc:Real", &["unit"], &[]),
    ("ssc:Integer", &[], &[]),
    ("ssc:Boolean", &[], &[]),
    ("ssc:String", &[], &[]),
    (
        "ssc:Enumeration",
        &["name"],
        &["ssc:Item", "ssc:Annotations"],
    ),
    ("ssc:Binary", &["mime-type"], &[]),
    ("ssc:Item", &["name", "value"], &[]),
    ("ssc:Unit", &["name"], &["ssc:BaseUnit", "ssc:Annotations"]),
    (
        "ssc:BaseUnit",
        &[
            "kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset",
        ],
        &[],
    ),
    ("ssc:Annotations", &[], &["ssc:Annotation"]),
    ("ssc:LinearTransformation", &["factor", "offset"], &[]),
    ("ssc:BooleanMappingTransformation", &[], &["ssc:MapEntry"]),
    ("ssc:IntegerMappingTransformation", &[], &["ssc:MapEntry"]),
    (
        "ssc:EnumerationMappingTransformation",
        &[],
        &["ssc:MapEntry"],
    ),
    ("ssc:MapEntry", &["source", "target"], &[]),
    (
        "ssv:ParameterSet",
        DOCUMENT,
        &[
            "ssv:Enumerations",
            "ssv:Units",
            "ssv:Parameters",
            "ssv:Annotations",
        ],
    ),
    ("ssv:Parameters", &[], &["ssv:Parameter"]),
    (
        "ssv:Parameter",
        &["name"],
        &[
            "ssv:Real",
            "ssv:Integer",
            "ssv:Boolean",
            "ssv:String",
            "ssv:Enumeration",
            "ssv:Binary",
            "ssv:Annotations",
        ],
    ),
    ("ssv:Real", &["value", "unit"], &[]),
    ("ssv:Integer", &["value"], &[]),
    ("ssv:Boolean", &["value"], &[]),
    ("ssv:String", &["value"], &[]),
    ("ssv:Enumeration", &["value", "name"], &[]),
    ("ssv:Binary", &["mime-type", "value"], &[]),
    ("ssv:Enumerations", &[], &["ssc:Enumeration"]),
    ("ssv:Units", &[], &["ssc:Unit"]),
    ("ssv:Annotations", &[], &["ssc:Annotation"]),
];

/// An element's `short:Local` name in an SSP namespace, as its two parts:
/// compared with the table's names in place, so that checking a document
/// builds no string per element.
#[derive(Debug, Clone, Copy)]
struct Key<'a> {
    ns: &'static str,
    local: &'a str,
}

impl Key<'_> {
    /// Whether this is `name` (`short:Local`).
    fn is(&self, name: &str) -> bool {
        // The length first, as a string comparison does: most of the
        // table's names differ in it.
        let n = self.ns.len();
        name.len() == n + 1 + self.local.len()
            && name.as_bytes()[n] == b':'
            && name.starts_with(self.ns)
            && name.ends_with(self.local)
    }
}

/// The key of an element in an SSP namespace.
fn key<'a>(e: &'a Element) -> Option<Key<'a>> {
    let ns = short(e.namespace.as_deref()?)?;
    Some(Key {
        ns,
        local: e.local_name(),
    })
}

/// Checks `root` and everything under it (the document's root must be
/// `ssd:SystemStructureDescription` or `ssv:ParameterSet`). The error is
/// the element at fault with its message.
pub(super) fn check<'e, 't>(root: &'e Element<'t>) -> Result<(), (&'e Element<'t>, String)> {
    // Depth-first without recursion (depth is bounded by the XML reader,
    // but a loop keeps the stack flat anyway).
    let mut todo = vec![root];
    while let Some(e) = todo.pop() {
        let Some(k) = key(e) else {
            return Err((
                e,
                format!(
                    "<{}> is not an element of SSP 1.0 ({}); extensions go inside <ssc:Annotation>",
                    e.name,
                    e.namespace
                        .as_deref()
                        .map_or("in no namespace".to_string(), |n| format!("namespace {n}"))
                ),
            ));
        };
        let Some((_, attrs, children)) = TABLE.iter().find(|(n, _, _)| k.is(n)) else {
            return Err((e, format!("<{}> is not an element of SSP 1.0", e.name)));
        };
        for (a, _) in &e.attrs {
            // Prefixed attributes (namespace declarations, other
            // vocabularies) are outside the SSP schemas' say.
            if a.contains(':') || a == "xmlns" {
                continue;
            }
            if !attrs.contains(&&**a) && !TOP.contains(&&**a) {
                let mut known: Vec<&str> = attrs.to_vec();
                known.extend(TOP);
                return Err((
                    e,
                    format!(
                        "<{}> has no attribute '{a}' in SSP 1.0 (it takes: {})",
                        e.name,
                        known.join(", ")
                    ),
                ));
            }
        }
        if children == &["*"] {
            continue;
        }
        for c in &e.children {
            if key(c).is_some_and(|ck| children.iter().any(|n| ck.is(n))) {
                todo.push(c);
                continue;
            }
            let expected: Vec<&str> = children
                .iter()
                .map(|c| c.split_once(':').map_or(*c, |(_, l)| l))
                .collect();
            return Err((
                c,
                format!(
                    "<{}> is not allowed inside <{}> in SSP 1.0 (allowed: {})",
                    c.name,
                    e.name,
                    if expected.is_empty() {
                        "no elements".to_string()
                    } else {
                        expected.join(", ")
                    }
                ),
            ));
        }
    }
    Ok(())
}

/// The connector type element names SSP defines (`ssc:Real`, ...).
pub(super) fn is_type(e: &Element) -> bool {
    key(e).is_some_and(|k| TYPES.iter().any(|t| k.is(t)))
}
