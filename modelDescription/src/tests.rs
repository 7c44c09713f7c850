use super::*;

#[derive(Default)]
struct Toy {
    c: f64,
    v: f64,
    f: f64,
    n: i32,
}

impl Describe for Toy {
    const MODEL_IDENTIFIER: &'static str = "Toy";
    const DESCRIPTION: &'static str = "A <toy> & \"friends\"";
    const NOTES: &'static str = "Default c from <a> & b.\n\n  Second paragraph [Zamahsari 2010].\n";
    const VARIABLES: &'static [Var<Self>] = &[
        Var::parameter("c", "N.s/m", "damping", |m: &Toy| m.c, |m, x| m.c = x).min(0.0),
        Var::input("v_rel", "m/s", "relative velocity", |m| m.v, |m, x| m.v = x),
        Var::output("force", "N", "force on the body", |m: &Toy| m.f).depends_on(&["v_rel"]),
        Var::integer_output("count", "switches", |m| m.n),
    ];
}

#[derive(Default)]
struct Toy2;

impl Describe for Toy2 {
    const MODEL_IDENTIFIER: &'static str = "Toy";
    const DESCRIPTION: &'static str = "A <toy> & \"friends\"";
    const VARIABLES: &'static [Var<Self>] = &[
        Var::parameter("c", "N.s/m", "damping", |_: &Toy2| 0.0, |_, _| {}).min(0.0),
        Var::input("v_rel", "m/s", "relative velocity", |_| 0.0, |_, _| {}),
        Var::output("force", "N", "force on the body", |_| 0.0).depends_on(&["v_rel"]),
        Var::integer_output("count", "switch count", |_| 0),
    ];
}

#[test]
fn xml_has_the_structure_fmi_requires() {
    let xml = model_description_xml::<Toy>();
    assert!(
        xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>"),
        "no BOM, declaration first"
    );
    assert!(xml.contains("fmiVersion=\"2.0\""));
    assert!(xml.contains("description=\"A &lt;toy&gt; &amp; &quot;friends&quot;\""));
    assert!(xml.contains("<Unit name=\"N.s/m\">"));
    assert!(xml.contains("<BaseUnit kg=\"1\" s=\"-1\"/>"));
    // Index 3 (1-based) = force, depending on index 2 = v_rel; count is index 4, discrete.
    assert!(xml.contains("<Unknown index=\"3\" dependencies=\"2\"/>"));
    assert!(xml.contains("<Unknown index=\"4\" dependencies=\"\"/>"));
    assert!(xml.contains("variability=\"discrete\""));
    // No initial on the input, no start on calculated outputs.
    let input = xml
        .split("name=\"v_rel\"")
        .nth(1)
        .unwrap()
        .split("</ScalarVariable>")
        .next()
        .unwrap();
    assert!(!input.contains("initial="));
    let output = xml
        .split("name=\"force\"")
        .nth(1)
        .unwrap()
        .split("</ScalarVariable>")
        .next()
        .unwrap();
    assert!(!output.contains("start="));
}

#[test]
fn guid_is_a_hash_of_the_declaration() {
    assert_eq!(guid::<Toy>(), guid::<Toy>());
    assert_ne!(
        guid::<Toy>(),
        guid::<Toy2>(),
        "a changed description must change the GUID"
    );
    let g = guid::<Toy>();
    assert_eq!(g.len(), 38);
    assert!(g.starts_with('{') && g.ends_with('}'));
}

#[test]
fn legal_combinations_follow_the_standard_table() {
    use Causality::*;
    use Initial::*;
    use Variability::*;
    assert!(is_legal_combination(Parameter, Fixed, Some(Exact)));
    assert!(is_legal_combination(Parameter, Tunable, Some(Exact)));
    assert!(!is_legal_combination(Parameter, Continuous, Some(Exact)));
    assert!(!is_legal_combination(Parameter, Fixed, Some(Calculated)));
    assert!(is_legal_combination(Input, Continuous, None));
    assert!(!is_legal_combination(Input, Continuous, Some(Exact)));
    assert!(!is_legal_combination(Input, Fixed, None));
    assert!(is_legal_combination(Output, Continuous, Some(Calculated)));
    assert!(is_legal_combination(Output, Constant, Some(Exact)));
    assert!(!is_legal_combination(Output, Fixed, Some(Calculated)));
    assert!(is_legal_combination(
        CalculatedParameter,
        Fixed,
        Some(Calculated)
    ));
    assert!(!is_legal_combination(
        CalculatedParameter,
        Fixed,
        Some(Exact)
    ));
    assert!(!is_legal_combination(
        CalculatedParameter,
        Continuous,
        Some(Calculated)
    ));
}

#[test]
fn table_problems_are_found() {
    assert!(
        table_problems::<Toy>().is_empty(),
        "{:?}",
        table_problems::<Toy>()
    );

    #[derive(Default)]
    struct Bad;
    impl Describe for Bad {
        const MODEL_IDENTIFIER: &'static str = "Bad";
        const DESCRIPTION: &'static str = "";
        const VARIABLES: &'static [Var<Self>] = &[
            Var::parameter("x", "furlong", "", |_: &Bad| -1.0, |_, _| {}).min(0.0),
            Var::parameter("x", "", "", |_| 0.0, |_, _| {}),
            Var::output("y-1", "", "", |_| 0.0).depends_on(&["x"]),
        ];
    }
    let p = table_problems::<Bad>().join("\n");
    assert!(p.contains("unit 'furlong'"), "{p}");
    assert!(p.contains("declared twice"), "{p}");
    assert!(p.contains("outside [min, max]"), "{p}");
    assert!(p.contains("not a structured FMI name"), "{p}");
    assert!(p.contains("which is no input"), "{p}");
}

#[test]
fn reals_round_trip_through_their_text() {
    for x in [0.1, 1e-6, 262144e-6, 1.0 / 3.0, -4.8e-7, 1e22, 0.0] {
        assert_eq!(
            format_real(x).parse::<f64>().unwrap().to_bits(),
            x.to_bits()
        );
    }
}

#[test]
fn structured_names() {
    assert!(is_structured_name("front.v_rel"));
    assert!(is_structured_name("drive.f_tyre_dyn"));
    assert!(!is_structured_name("front..v"));
    assert!(!is_structured_name("1st"));
    assert!(!is_structured_name("a-b"));
}

#[test]
fn documentation_lists_every_variable() {
    let html = documentation_html::<Toy>();
    for v in Toy::VARIABLES {
        assert!(html.contains(&format!("<code>{}</code>", v.name)));
    }
    assert!(variables_markdown::<Toy>().lines().count() == 2 + Toy::VARIABLES.len());
}

#[test]
fn documentation_carries_the_notes_as_escaped_paragraphs() {
    let html = documentation_html::<Toy>();
    assert!(html.contains(
        "<h2>Defaults and sources</h2>\n<p>Default c from &lt;a&gt; &amp; b.</p>\n<p>Second paragraph [Zamahsari 2010].</p>\n"
    ));
    // The notes are documentation only: the model description (and so the GUID) is the
    // same with or without them.
    assert!(!model_description_xml::<Toy>().contains("Second paragraph"));
    assert!(!documentation_html::<Toy2>().contains("<h2>"));
    // The cited key brings its full reference, and only the cited one.
    assert!(html.contains("<h2>References</h2>\n<ul>\n<li>[Zamahsari 2010] Mohamad Haniff bin Zamahsari, &quot;Studies"));
    assert_eq!(html.matches("<li>").count(), 1);
}

#[test]
fn references_have_distinct_keys_and_end_as_sentences() {
    use crate::references::REFERENCES;
    for (i, r) in REFERENCES.iter().enumerate() {
        assert!(
            REFERENCES[..i].iter().all(|q| q.key != r.key),
            "{} twice",
            r.key
        );
        assert!(r.text.ends_with('.'), "{}", r.key);
    }
}

#[test]
fn readme_lists_every_reference_as_the_table_gives_it() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md"))
        .expect("the workspace README");
    let flat = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    let readme = flat(&readme);
    for r in crate::references::REFERENCES {
        let entry = flat(&format!("- [{}] {}", r.key, r.text));
        assert!(readme.contains(&entry), "README lacks: {entry}");
    }
}
