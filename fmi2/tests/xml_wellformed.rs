//! The element tree refuses every document that is not well-formed XML 1.0
//! with namespaces, at the line and column of the fault, and bounds what a
//! document can make it do (depth, time).

#![allow(clippy::unwrap_used)]

use fmi2::description::ModelDescription;
use fmi2::xml::{parse_tree, MAX_DEPTH};

/// `line:column: message` of the error `text` gives.
fn refused(text: &str) -> String {
    let e = parse_tree(text).unwrap_err();
    format!("{}:{}: {}", e.line, e.column, e.message)
}

#[test]
fn a_well_formed_document_with_namespaces_and_references_reads() {
    let text = "\u{FEFF}<?xml version=\"1.0\"?>\n<!-- a comment -->\n<?pi data?>\n\
        <s:Root xmlns:s=\"urn:s\" a=\"&lt;&#65;&#x42;&amp;\">\n  <s:Child xmlns:t=\"urn:t\" t:b=\"1\">text &amp; more<![CDATA[<raw>]]></s:Child>\n  <Plain/>\n</s:Root>\n<!-- after -->\n";
    let root = parse_tree(text).unwrap();
    assert_eq!(root.name, "s:Root");
    assert_eq!(root.attr("a"), Some("<AB&"));
    assert_eq!(root.children.len(), 2);
    assert_eq!((root.children[1].line, root.children[1].column), (6, 3));
}

#[test]
fn each_fault_is_refused_where_it_is() {
    // A broken comment would swallow what follows it up to the next
    // comment's end: the "--" of that comment's start is refused.
    let swallowing = "<a>\n  <!-- inde->\n  <b/>\n  <!-- next -->\n</a>";
    assert_eq!(
        refused(swallowing),
        "2:3: XML error: ill-formed document: forbidden string `--` was found in a comment"
    );
    // With no later comment it is never closed.
    assert_eq!(
        refused("<a>\n  <!-- inde->\n  <b/>\n</a>"),
        "2:3: XML error: syntax error: comment not closed: `-->` not found before end of input"
    );
    assert_eq!(
        refused("<a>\n  <b x=\"1\u{0}\"/>\n</a>"),
        "2:10: the character U+0000 is not allowed in XML"
    );
    assert_eq!(
        refused("<a>\u{1}</a>"),
        "1:4: the character U+0001 is not allowed in XML"
    );
    assert_eq!(
        refused("<a>\n  <b x=\"1\" <c/>\n</a>"),
        "2:3: bad attribute in <b>: position 10: attribute key must be directly followed by `=` or space"
    );
    assert_eq!(
        refused("<a>\n  <b x=\"1\" y=\"2\" x=\"3\"/>\n</a>"),
        "2:3: <b> gives the attribute 'x' twice (an attribute appears once per element)"
    );
    // Past the few attributes compared pairwise: the same answer, found
    // in linear time (quick-xml's own check was quadratic).
    let many: String = (0..10_000).map(|i| format!(" a{i}=\"{i}\"")).collect();
    assert_eq!(
        refused(&format!("<a{many} a9999=\"again\"/>")),
        "1:1: <a> gives the attribute 'a9999' twice (an attribute appears once per element)"
    );
    assert!(parse_tree(&format!("<a{many}/>")).is_ok_and(|a| a.attrs.len() == 10_000));
    // Very many declarations in scope: each name still finds the
    // innermost one, and an inner one ends with its element.
    let decls: String = (0..10_000)
        .map(|i| format!(" xmlns:p{i}=\"urn:{i}\""))
        .collect();
    let text =
        format!("<a{decls}><p0:b xmlns:p0=\"urn:inner\"><p0:c/></p0:b><p0:d/><p9999:e/></a>");
    let root = parse_tree(&text).unwrap();
    let ns = |e: &fmi2::xml::Element| e.namespace.as_deref().map(str::to_string);
    assert_eq!(ns(&root.children[0]).as_deref(), Some("urn:inner"));
    assert_eq!(
        ns(&root.children[0].children[0]).as_deref(),
        Some("urn:inner")
    );
    assert_eq!(ns(&root.children[1]).as_deref(), Some("urn:0"));
    assert_eq!(ns(&root.children[2]).as_deref(), Some("urn:9999"));
    assert_eq!(
        refused("<a x=\"1 < 2\"/>"),
        "1:1: the value of x in <a> holds a '<' (write &lt;)"
    );
    assert_eq!(
        refused("<a>\n  <x:b/>\n</a>"),
        "2:3: the namespace prefix 'x' of 'x:b' is not declared (no xmlns:x in scope)"
    );
    assert!(parse_tree("<a xmlns:x=\"urn:x\"><x:b/></a>").is_ok());
    assert_eq!(
        refused("<a><b xmlns:x=\"urn:x\"/><x:c/></a>"),
        "1:24: the namespace prefix 'x' of 'x:c' is not declared (no xmlns:x in scope)"
    );
    assert_eq!(
        refused("<a y:z=\"1\"/>"),
        "1:1: the namespace prefix 'y' of 'y:z' is not declared (no xmlns:y in scope)"
    );
    assert_eq!(
        refused("<a>\n  <b></c>\n</a>"),
        "2:6: XML error: ill-formed document: expected `</b>`, but `</c>` was found"
    );
    assert_eq!(
        refused("<a/>\n<b/>"),
        "2:1: a second root element (a document has exactly one)"
    );
    assert_eq!(refused("<a/>\ntail"), "2:1: text outside the root element");
    assert_eq!(
        refused("<!DOCTYPE a [<!ENTITY x \"y\">]>\n<a/>"),
        "1:1: a document type declaration (<!DOCTYPE>) is not accepted"
    );
    assert_eq!(
        refused("<a/>\n<?xml version=\"1.0\"?>"),
        "2:1: an XML declaration is only allowed at the very start of the document"
    );
    assert_eq!(
        refused("<a>\n  one &nbsp; two\n</a>"),
        "2:7: unknown or forbidden reference &nbsp;"
    );
    assert_eq!(
        refused("<a>&#0;</a>"),
        "1:4: unknown or forbidden reference &#0;"
    );
    assert_eq!(
        refused("<a x=\"&bogus;\"/>"),
        "1:1: bad value of x in <a>: at 1..6: unrecognized entity `bogus`"
    );
    assert_eq!(
        refused("<1a/>"),
        "1:1: the element name '1a' is not a valid XML name"
    );
    assert_eq!(
        refused("<a:/>"),
        "1:1: the element name 'a:' is not a valid XML name"
    );
    assert_eq!(refused("  "), "1:1: the document has no root element");
    // The XML declaration by XML 1.0's production, not whatever follows
    // `<?xml`.
    for (decl, why) in [
        (
            "<?xml version=\"1.0\" e<ncoding=\"UTF-8\"?>",
            "'e<ncoding=\"U' where version, encoding or standalone belongs",
        ),
        ("<?xml encoding=\"UTF-8\"?>", "it has no version"),
        ("<?xml?>", "it has no version"),
        (
            "<?xml encoding=\"UTF-8\" version=\"1.0\"?>",
            "version is out of order or given twice (version, encoding, standalone)",
        ),
        (
            "<?xml version=\"2.0\"?>",
            "version=\"2.0\" is not a valid version",
        ),
        ("<?xml version=1.0?>", "the value of version is not quoted"),
        (
            "<?xml version=\"1.0\"encoding=\"UTF-8\"?>",
            "white space is needed before each pseudo-attribute",
        ),
        (
            "<?xml version=\"1.0\" standalone=\"maybe\"?>",
            "standalone=\"maybe\" is not a valid standalone",
        ),
        (
            "<?xml version=\"1.0\" encoding=\"8bit\"?>",
            "encoding=\"8bit\" is not a valid encoding",
        ),
    ] {
        assert_eq!(
            refused(&format!("{decl}\n<a/>")),
            format!("1:1: malformed XML declaration: {why}"),
            "{decl}"
        );
    }
    for decl in [
        "<?xml version=\"1.0\"?>",
        "<?xml version='1.0' encoding='utf-8' standalone='no' ?>",
        "<?xml version = \"1.1\"  encoding = \"ISO-8859-1\"?>",
    ] {
        assert!(parse_tree(&format!("{decl}\n<a/>")).is_ok(), "{decl}");
    }
    assert_eq!(
        refused("<a>\n<b>\n</a>"),
        "3:1: XML error: ill-formed document: expected `</b>`, but `</a>` was found"
    );
}

#[test]
fn nesting_is_bounded_without_recursion() {
    let ok = format!("{}{}", "<a>".repeat(MAX_DEPTH), "</a>".repeat(MAX_DEPTH));
    assert!(parse_tree(&ok).is_ok());
    // 100 000 levels: refused at the first level too deep, long before the
    // stack or the memory would matter.
    let deep = format!("{}{}", "<a>".repeat(100_000), "</a>".repeat(100_000));
    assert_eq!(
        refused(&deep),
        format!(
            "1:{}: elements nest deeper than {MAX_DEPTH} levels",
            3 * MAX_DEPTH + 1
        )
    );
}

#[test]
fn a_model_description_with_a_hundred_thousand_variables_reads_whole() {
    // The time is in the benchmark (`cargo bench -p fmi2 --bench read`);
    // here the result: every variable, in order, with its line.
    let n = 100_000;
    let mut text = String::from(
        "<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"M\" guid=\"g\">\n<CoSimulation modelIdentifier=\"M\"/>\n<ModelVariables>\n",
    );
    for i in 0..n {
        text.push_str(&format!(
            "<ScalarVariable name=\"x{i}\" valueReference=\"{i}\" causality=\"parameter\" variability=\"fixed\"><Real start=\"{i}\"/></ScalarVariable>\n"
        ));
    }
    text.push_str("</ModelVariables>\n<ModelStructure/>\n</fmiModelDescription>\n");
    let d = ModelDescription::from_xml(&text).unwrap();
    assert_eq!(d.model_variables.len(), n);
    assert_eq!(d.model_variables[n - 1].name, format!("x{}", n - 1));
}
