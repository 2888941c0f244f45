use super::*;

const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";

fn with_namespaces() -> Options {
    Options {
        namespaces: true,
        ..Options::default()
    }
}

fn strict(allowed: fn(&[Element]) -> bool) -> Options {
    Options {
        namespaces: false,
        max_depth: Some(4),
        forbid_characters: true,
        text: TextPolicy::ElementsOnly { allowed },
    }
}

fn nowhere(_: &[Element]) -> bool {
    false
}

fn err(xml: &str, options: &Options) -> TreeError {
    match parse(xml, options) {
        Ok(root) => panic!("parsed: {root:?}"),
        Err(e) => e,
    }
}

#[test]
fn elements_keep_names_attributes_children_and_lines() {
    let xml = "<?xml version=\"1.0\"?>\n<!-- c -->\n<root a=\"1\" b='x &amp; y'>\n  <one/>\n  <two k=\"v\">\n    <three/>\n  </two>\n  <one/>\n</root>\n";
    let root = parse(xml, &Options::default()).unwrap();
    assert_eq!((root.name.as_str(), root.line), ("root", 3));
    assert_eq!(root.attribute("a"), Some("1"));
    assert_eq!(root.attribute("b"), Some("x & y"));
    assert_eq!(root.attribute("c"), None);
    let names: Vec<(&str, usize)> = root
        .children
        .iter()
        .map(|c| (c.name.as_str(), c.line))
        .collect();
    assert_eq!(names, [("one", 4), ("two", 5), ("one", 8)]);
    assert_eq!(root.child("two").unwrap().children[0].line, 6);
    assert_eq!(root.children_named("one").count(), 2);
    assert!(root.child("three").is_none());
}

#[test]
fn attribute_values_are_normalised_but_references_are_kept() {
    let root = parse("<r d=\"a\nb&#10;c&#9;d\te\"/>", &Options::default()).unwrap();
    assert_eq!(root.attribute("d"), Some("a b\nc\td e"));
}

#[test]
fn without_namespaces_names_and_attributes_stay_as_written() {
    let xml = "<x:r xmlns:x=\"urn:x\" xmlns=\"urn:d\" x:a=\"1\" b=\"2\"><x:Unit/></x:r>";
    let root = parse(xml, &Options::default()).unwrap();
    assert_eq!((root.name.as_str(), root.local.as_str()), ("x:r", "r"));
    assert_eq!(root.namespace, None);
    let keys: Vec<&str> = root.attributes.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(keys, ["xmlns:x", "xmlns", "x:a", "b"]);
    assert!(root.child("Unit").is_none());
    assert!(root.child("x:Unit").is_some());
    // An unbound prefix is nothing special without namespaces.
    assert!(parse("<q:r/>", &Options::default()).is_ok());
}

#[test]
fn namespaces_are_resolved_whatever_the_prefix() {
    for xml in [
        format!("<ssd:S xmlns:ssd=\"{SSD}\" name=\"n\"><ssd:System/></ssd:S>"),
        format!("<a:S xmlns:a=\"{SSD}\" name=\"n\"><a:System/></a:S>"),
        format!("<S xmlns=\"{SSD}\" name=\"n\"><System/></S>"),
    ] {
        let root = parse(&xml, &with_namespaces()).unwrap();
        assert!(root.is(SSD, "S"), "{xml}");
        assert!(root.children[0].is(SSD, "System"), "{xml}");
        assert_eq!(root.attributes, [("name".to_owned(), "n".to_owned())]);
    }
    let root = parse(
        &format!("<r xmlns:s=\"{SSD}\" xmlns:xsi=\"urn:xsi\" xsi:schemaLocation=\"l\" k=\"v\"><s:x/><y/></r>"),
        &with_namespaces(),
    )
    .unwrap();
    assert_eq!(root.namespace, None);
    assert_eq!(root.attributes, [("k".to_owned(), "v".to_owned())]);
    assert_eq!(root.children[0].name, "s:x");
    assert!(root.children[0].is(SSD, "x"));
    assert!(!root.children[1].is(SSD, "y"));
}

#[test]
fn unbound_prefixes_are_errors_with_namespaces() {
    let e = err("<r>\n<q:x/></r>", &with_namespaces());
    assert_eq!(e.line, 2);
    assert_eq!(
        e.to_string(),
        "line 2: <q:x>: the prefix \"q\" is not bound to a namespace"
    );
    let e = err("<r q:a=\"1\"/>", &with_namespaces());
    assert_eq!(
        e.kind.to_string(),
        "<r>: the prefix \"q\" of an attribute is not bound to a namespace"
    );
}

#[test]
fn malformed_documents_are_refused_with_their_line() {
    let e = err("<r>\n<a>\n</b>\n</r>", &Options::default());
    assert!(matches!(e.kind, TreeErrorKind::Syntax(_)), "{e:?}");
    assert_eq!(e.line, 3);
    let e = err("<r/>\n<s/>", &Options::default());
    assert_eq!(
        e.to_string(),
        "line 2: element <s> after the end of the root element"
    );
    let e = err("<r>\n<a>\n", &Options::default());
    assert_eq!(
        e.to_string(),
        "line 3: the document ends inside <a> opened on line 2"
    );
    let e = err("  \n", &Options::default());
    assert_eq!(e.to_string(), "line 2: there is no root element");
    let e = err("<r a=\"1\" a=\"2\"/>", &Options::default());
    assert!(
        matches!(&e.kind, TreeErrorKind::Attribute { element, .. } if element == "r"),
        "{e:?}"
    );
    let e = err("<r a=\"&bogus;\"/>", &Options::default());
    assert!(
        matches!(&e.kind, TreeErrorKind::AttributeValue { element, .. } if element == "r"),
        "{e:?}"
    );
}

#[test]
fn doctype_entities_are_never_expanded() {
    let doctype = "<!DOCTYPE r [<!ENTITY e \"expanded\">]>\n";
    let root = parse(&format!("{doctype}<r a=\"x\"/>"), &Options::default()).unwrap();
    assert_eq!(root.attribute("a"), Some("x"));
    let e = err(&format!("{doctype}<r a=\"&e;\"/>"), &Options::default());
    assert!(
        matches!(e.kind, TreeErrorKind::AttributeValue { .. }),
        "{e:?}"
    );
    // As text, the reference is what the text policy makes of it.
    let root = parse(&format!("{doctype}<r>&e;</r>"), &Options::default()).unwrap();
    assert!(root.children.is_empty());
    let e = err(&format!("{doctype}<r>&e;</r>"), &strict(nowhere));
    assert_eq!(
        e.to_string(),
        "line 2: text \"&e;\" inside <r>, where only elements are allowed"
    );
}

#[test]
fn depth_beyond_the_limit_is_refused_empty_elements_included() {
    let options = strict(nowhere);
    assert!(parse("<a><b><c><d/></c></b></a>", &options).is_ok());
    let e = err("<a><b><c><d>\n<e/></d></c></b></a>", &options);
    assert_eq!(e.to_string(), "line 2: elements nest more than 4 deep");
    let e = err("<a><b><c><d><e></e></d></c></b></a>", &options);
    assert!(matches!(e.kind, TreeErrorKind::TooDeep { limit: 4 }));
    // Without a limit, depth is free.
    let deep = format!("{}{}", "<a>".repeat(1000), "</a>".repeat(1000));
    assert!(parse(&deep, &Options::default()).is_ok());
}

#[test]
fn forbidden_characters_are_refused_before_anything_else() {
    let e = err("<r>\n\n<a>\u{1}</r", &strict(nowhere));
    assert_eq!(
        e.to_string(),
        "line 3: character U+0001 is not allowed in XML"
    );
    let e = err("<r a=\"\0\"/>", &strict(nowhere));
    assert!(matches!(
        e.kind,
        TreeErrorKind::ForbiddenCharacter { code: 0 }
    ));
    // Unchecked, quick-xml lets them through.
    assert!(parse("<r a=\"\u{1}\"/>", &Options::default()).is_ok());
}

#[test]
fn text_is_skipped_or_refused_by_the_policy() {
    let xml = "<r>\n  <a>some text</a>  <![CDATA[data]]> &amp; </r>\ntrailing";
    let root = parse(xml, &Options::default()).unwrap();
    assert_eq!(root.children.len(), 1);

    let e = err("<r>\n  <a>\n\n   text here  \n</a></r>", &strict(nowhere));
    assert_eq!(e.line, 4, "the line of the first non-blank character");
    assert_eq!(
        e.kind.to_string(),
        "text \"text here\" inside <a>, where only elements are allowed"
    );
    let e = err("<r>\n<![CDATA[\ndata]]></r>", &strict(nowhere));
    assert_eq!(e.line, 3);
    assert!(
        matches!(&e.kind, TreeErrorKind::Text { text, place } if text == "data" && *place == TextPlace::Inside("r".into())),
        "{e:?}"
    );
    let e = err("<r/>\nafter", &strict(nowhere));
    assert!(
        matches!(
            &e.kind,
            TreeErrorKind::Text {
                place: TextPlace::OutsideRoot,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.kind.to_string(),
        "text \"after\" outside the root element, where only elements are allowed"
    );
    let long = format!("<r>{}</r>", "x".repeat(10_000));
    let e = err(&long, &strict(nowhere));
    assert!(e.to_string().len() < 120, "{e}");
    // Whitespace is never text to refuse.
    assert!(parse("<r>\n\t <a/> \r\n</r>\n", &strict(nowhere)).is_ok());
}

#[test]
fn text_is_allowed_where_the_policy_says_so() {
    fn inside_note(open: &[Element]) -> bool {
        open.iter().any(|el| el.name == "note")
    }
    let options = strict(inside_note);
    assert!(parse(
        "<r><note>free <b>text</b> &amp; <![CDATA[<x>]]></note></r>",
        &options
    )
    .is_ok());
    let e = err("<r><note/>text</r>", &options);
    assert!(
        matches!(&e.kind, TreeErrorKind::Text { place, .. } if *place == TextPlace::Inside("r".into())),
        "{e:?}"
    );
}

#[test]
fn byte_order_mark_declaration_and_processing_instructions_are_skipped() {
    let xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!DOCTYPE r>\n<?tool hint?>\n<r> <!-- c --> </r>";
    let root = parse(xml, &strict(nowhere)).unwrap();
    assert_eq!((root.name.as_str(), root.line), ("r", 4));
    let root = parse(&format!("\u{feff}{xml}"), &strict(nowhere)).unwrap();
    assert_eq!(root.name, "r");
}

#[test]
fn quick_xmls_own_nesting_limit_is_reported_at_its_line() {
    // Without a depth limit of the caller's, quick-xml refuses 65 536 levels itself; the
    // error is on the line of the element that passes the limit, not line 1.
    let mut deep = String::from("<r>\n\n");
    for _ in 0..70_000 {
        deep.push_str("<a>\n");
    }
    let e = err(&deep, &with_namespaces());
    assert!(matches!(e.kind, TreeErrorKind::Syntax(_)), "{e}");
    assert_eq!(e.line, 65_537, "{e}");
}

#[test]
fn carriage_returns_end_lines_alone_or_before_a_line_feed() {
    // XML 1.0 (2.11) reads CR LF and a lone CR as one line end each.
    for end in ["\r", "\r\n", "\n"] {
        let xml = ["<r>", "  <a/>", "  <b x='1' x='2'/>", "</r>"].join(end);
        let e = err(&xml, &Options::default());
        assert_eq!(e.line, 3, "line ends {end:?}: {e}");
        let deep = ["<r>", "<a>", "<a>", "<a>", "<a>", "<a>"].join(end);
        let e = err(
            &deep,
            &Options {
                max_depth: Some(4),
                ..Options::default()
            },
        );
        assert!(matches!(e.kind, TreeErrorKind::TooDeep { .. }), "{e}");
        assert_eq!(e.line, 5, "line ends {end:?}: {e}");
        let root = parse(&["<r>", "", "<a/>", "</r>"].join(end), &Options::default()).unwrap();
        assert_eq!(root.children[0].line, 3, "line ends {end:?}");
    }
}
