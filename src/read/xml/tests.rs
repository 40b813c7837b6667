//! Tests of the XML adapter.

use super::*;

fn all(text: &str) -> Result<Vec<Node<'_>>, Error> {
    let mut s = XmlReader::new(text, "t.xml");
    let mut out = Vec::new();
    loop {
        let node = s.next()?;
        let end = matches!(node, Node::Eof);
        out.push(node);
        if end {
            return Ok(out);
        }
    }
}

fn texts(nodes: &[Node<'_>]) -> Vec<String> {
    nodes
        .iter()
        .filter_map(|n| match n {
            Node::Text { text, .. } => Some(text.get().into_owned()),
            _ => None,
        })
        .collect()
}

#[test]
fn positions_point_at_elements_and_values() {
    let text = "<?xml version=\"1.0\"?>\n<a>\n  <b x=\"1\" p:y='2'/>\n</a>\n";
    let nodes = all(text).unwrap();
    let Node::Empty(b) = &nodes[2] else { panic!("{nodes:?}") };
    assert_eq!(b.name, "b");
    assert_eq!(crate::error::line_column(text, b.offset), (3, 3));
    assert_eq!(&text[b.attr("x").unwrap().offset..][..1], "1");
    assert_eq!(b.attr("y").unwrap().value, "2", "prefixes are dropped");
    let Node::End { name, offset } = &nodes[4] else { panic!("{nodes:?}") };
    assert_eq!((*name, &text[*offset..*offset + 4]), ("a", "</a>"));
}

#[test]
fn doctype_and_entities_are_refused() {
    let err = all("<!DOCTYPE a [<!ENTITY e \"x\">]>\n<a>&e;</a>").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:1:1: document type declaration"), "{err}");
    let err = all("<?xml version=\"1.0\"?>\n<!DOCTYPE a [<!ENTITY e \"x\"").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:2:1: document type declaration"), "unterminated too: {err}");
    let err = all("<a>&e;</a>").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:1:4: unknown entity `&e;`"), "{err}");
    let err = all("<a v=\"x&e;\"/>").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:1:8: attribute `v` of `<a>`: unknown entity `&e;`"), "{err}");
}

#[test]
fn references_resolve() {
    let nodes = all("<a t=\"x&#x0A;y&apos;&amp;&lt;\">&lt;&#65;&#x42;</a>").unwrap();
    let Node::Start(a) = &nodes[0] else { panic!() };
    assert_eq!(a.attr("t").unwrap().value, "x\ny'&<");
    assert_eq!(texts(&nodes).concat(), "<AB");
}

#[test]
fn structure_errors_have_positions() {
    let err = all("<a>\n<b>\n").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:3:1: unexpected end of file inside `<b>`; expected `</b>`"), "{err}");
    let err = all("<a/><b/>").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:1:5: second root element"), "{err}");
    let err = all("<a/>junk").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:1:5: text outside the root"), "{err}");
    let err = all("<a/>\n<![CDATA[x]]>").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:2:1: CDATA outside the root"), "{err}");
    let err = all("<a/>&amp;").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:1:5: reference outside the root"), "{err}");
    let err = all("<a>\n</b>").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:2:1: end tag `</b>` does not match the open `<a>`; expected `</a>`"), "{err}");
    let err = all("<a x='1' x='2'/>").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:1:10: attribute `x` appears twice in `<a>`"), "{err}");
    let err = all("<a p:x='1' q:x='2'/>").unwrap_err().to_string();
    assert!(err.contains("attribute `x` appears twice"), "prefixes are dropped before the check: {err}");
    let err = all("").unwrap_err().to_string();
    assert!(err.contains("no root element"), "{err}");
    let err = all("<!-- only a comment -->\n").unwrap_err().to_string();
    assert!(err.contains("no root element"), "{err}");
}

#[test]
fn repeats_among_many_attributes_are_found() {
    let many: String = (0..40).map(|i| format!(" a{i}='{i}'")).collect();
    let text = format!("<e{many}/>");
    let nodes = all(&text).unwrap();
    let Node::Empty(e) = &nodes[0] else { panic!() };
    assert_eq!((e.attrs.len(), e.attr("a39").unwrap().value.as_ref()), (40, "39"));
    for repeat in ["a0", "a20", "a39"] {
        let err = all(&format!("<e{many} {repeat}='x'/>")).unwrap_err().to_string();
        assert!(err.contains(&format!("attribute `{repeat}` appears twice in `<e>`")), "{err}");
    }
}

#[test]
fn malformed_markup_is_named() {
    let cases = [
        ("<a><!-- open", "t.xml:1:4: unterminated comment; expected `-->`"),
        ("<a><![CDATA[x</a>", "t.xml:1:4: unterminated CDATA section; expected `]]>`"),
        ("<a><?pi", "t.xml:1:4: unterminated processing instruction"),
        ("<a><!ELEMENT a></a>", "t.xml:1:4: unknown `<!` markup"),
        ("<a v=\"x<y\"/>", "t.xml:1:8: malformed attribute in `<a>`: `<` in the value of `v`"),
        ("<a v=\"1\"w=\"2\"/>", "t.xml:1:9: malformed attribute in `<a>`: no space before it"),
        ("<a v/>", "t.xml:1:5: malformed attribute in `<a>`: a name without `=` and value"),
        ("<a v=1/>", "t.xml:1:6: malformed attribute in `<a>`: a value that is not quoted"),
        ("<a v=/>", "t.xml:1:6: malformed attribute in `<a>`: `=` without a value"),
        ("<a 1v='1'/>", "t.xml:1:4: malformed attribute in `<a>`: `1v` is not an attribute name"),
        (
            "<a v=\"1",
            "t.xml:1:7: unexpected end of file in the value of attribute `v` of `<a>`; expected a closing quote",
        ),
        ("<p:a x='1' p:w = '2", "t.xml:1:19: unexpected end of file in the value of attribute `w` of `<a>`"),
        ("<a", "t.xml:1:1: unexpected end of file inside the tag `<a`"),
        ("<a>&#0;</a>", "t.xml:1:4: bad character reference `&#0;`"),
        ("<a>&#1;</a>", "t.xml:1:4: bad character reference `&#1;`"),
        ("<a>&#xD800;</a>", "t.xml:1:4: bad character reference `&#xD800;`"),
        ("<a>&#x+41;</a>", "t.xml:1:4: bad character reference"),
        ("<a>& b</a>", "t.xml:1:4: `&` that starts no reference"),
        ("<a v='&#1;'/>", "t.xml:1:7: attribute `v` of `<a>` holds U+0001, a character XML does not allow"),
        ("<a v='&#0;'/>", "t.xml:1:7: attribute `v` of `<a>`: bad character reference"),
        ("<a v='x & y'/>", "t.xml:1:9: attribute `v` of `<a>`: `&` that starts no reference"),
        ("</a>", "t.xml:1:1: end tag `</a>` without a start tag"),
        ("<a></a >x", "t.xml:1:9: text outside the root element"),
        ("<a></a x>", "t.xml:1:4: end tag `</a x>` does not match the open `<a>`"),
        ("<1a/>", "t.xml:1:1: `1a` after `<` where an element name should be; expected an XML name"),
        ("<a/ >", "t.xml:1:1: `a/` after `<` where an element name should be"),
        ("< a/>", "t.xml:1:1: nothing after `<` where an element name should be"),
        ("<p:a></q:a>", "t.xml:1:6: end tag `</q:a>` does not match the open `<p:a>`"),
    ];
    for (text, expected) in cases {
        let err = all(text).unwrap_err().to_string();
        assert!(err.starts_with(expected), "{text:?}: {err}");
    }
}

#[test]
fn newlines_and_whitespace_are_normalised() {
    let nodes = all("<a v=\"1\r\n2\t3\n4\">x\r\ny\rz<![CDATA[p\r\nq]]></a>").unwrap();
    let Node::Start(a) = &nodes[0] else { panic!() };
    assert_eq!(a.attr("v").unwrap().value, "1 2 3 4");
    assert_eq!(texts(&nodes), ["x\ny\nz", "p\nq"]);
}

#[test]
fn names_follow_the_xml_rules() {
    let nodes = all("<données ü.x-1='v' _a:b='w'><é/></données>").unwrap();
    let Node::Start(a) = &nodes[0] else { panic!() };
    assert_eq!(a.name, "données");
    assert_eq!(a.attr("ü.x-1").unwrap().value, "v");
    assert_eq!(a.attr("b").unwrap().value, "w");
    let Node::Empty(e) = &nodes[1] else { panic!("{nodes:?}") };
    assert_eq!(e.name, "é");
    assert!(all("<a\u{d7}/>").is_err(), "× is not a name character");
    assert!(all("<a x\u{d7}='1'/>").is_err(), "nor in an attribute name");
}

#[test]
fn plain_attributes_read_as_quick_xml_reads_them() {
    // What the short loop gives for a plain tag is what quick-xml's
    // iterator gives: names (prefix dropped), values and offsets.
    for tag in [
        "Key frame=\"12\" value=\"-3.5\" smooth=\"0\"",
        "Tangent side='left'\tinterpType=\"bezier\"  abscissaParam=\"-0.333\" p:ordinateParam=\"0\" ",
        "ChoregrapheProject xmlns=\"http://x\" xmlns:q=\"y\" xar_version=\"3\"",
        "Box name=\"Stand é\" empty=\"\"",
        "content",
    ] {
        let name_len = tag.find(' ').unwrap_or(tag.len());
        let mut fast = Vec::new();
        assert!(plain_attributes(tag, name_len, 100, &mut fast), "{tag}");
        let general: Vec<(String, String, usize)> = Attributes::new(tag, name_len)
            .map(|a| {
                let a = a.unwrap();
                let key = a.key.0;
                let short = if key.starts_with("xmlns") { key } else { local(key) };
                let Cow::Borrowed(value) = a.value else { panic!("owned value in {tag}") };
                (short.to_string(), value.to_string(), 100 + offset_within(tag, value))
            })
            .collect();
        let fast: Vec<(String, String, usize)> =
            fast.iter().map(|a| (a.name.to_string(), a.value.to_string(), a.offset)).collect();
        assert_eq!(fast, general, "{tag}");
    }
    // Anything else is left to the general path.
    for tag in [
        "a x = \"1\"",
        "a x=\"&amp;\"",
        "a x=\"1\ny\"",
        "a é=\"1\"",
        "a x=\"1\"y=\"2\"",
        "a x=\"1\" x=\"2\"",
        "a p:x=\"1\" q:x=\"2\"",
        "a x=1",
        "a x",
        "a x=\"1",
        "a 1x=\"1\"",
    ] {
        assert!(!plain_attributes(tag, 1, 0, &mut Vec::new()), "{tag}");
    }
}

#[test]
fn deep_nesting_is_refused() {
    let text = "<a>".repeat(MAX_DEPTH + 1);
    let err = all(&text).unwrap_err().to_string();
    assert!(err.starts_with(&format!("t.xml:1:{}: elements nested more than 256 levels", 3 * MAX_DEPTH + 1)), "{err}");
    let ok = format!("{}{}", "<a>".repeat(MAX_DEPTH), "</a>".repeat(MAX_DEPTH));
    assert!(all(&ok).is_ok());
}

#[test]
fn comments_are_skipped_with_their_content() {
    let nodes = all("<a><!--<b x='1'/>--><c/><?pi x?></a>").unwrap();
    let names: Vec<_> = nodes
        .iter()
        .filter_map(|n| match n {
            Node::Start(e) | Node::Empty(e) => Some(e.name),
            _ => None,
        })
        .collect();
    assert_eq!(names, ["a", "c"]);
}

#[test]
fn messages_quoting_input_stay_one_line() {
    assert_eq!(printable("a\nb\u{7}c\u{2028}é"), "a\\nb\\u{7}c\\u{2028}é");
    let s = XmlReader::new("<a/>", "f\n.xml");
    assert_eq!(s.error_at(0, "value \"1\n2\"").to_string(), "f\\n.xml:1:1: value \"1\\n2\"");
    let err = all("<a>\n<b\u{7}/>").unwrap_err().to_string();
    assert!(!err.contains('\u{7}') && err.contains("\\u{7}"), "{err}");
}

#[test]
fn byte_order_mark_keeps_offsets() {
    let text = "\u{feff}<a>\n <b v='1'/></a>";
    let nodes = all(text).unwrap();
    let Node::Empty(b) = &nodes[2] else { panic!("{nodes:?}") };
    assert_eq!(&text[b.offset..b.offset + 2], "<b");
    assert_eq!(&text[b.attr("v").unwrap().offset..][..1], "1");
    let err = all("\u{feff}<a>\n<b></a>").unwrap_err().to_string();
    assert!(err.starts_with("t.xml:2:4: end tag `</a>` does not match the open `<b>`"), "{err}");
}
