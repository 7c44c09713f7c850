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
    // Initial unknowns: force depends on the parameter c (index 1) and its feedthrough
    // input v_rel (2); count has no feedthrough: parameters only.
    let initial = xml.split("<InitialUnknowns>").nth(1).unwrap();
    assert!(
        initial.contains("<Unknown index=\"3\" dependencies=\"1 2\"/>"),
        "{xml}"
    );
    assert!(
        initial.contains("<Unknown index=\"4\" dependencies=\"1\"/>"),
        "{xml}"
    );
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

#[test]
fn fmi3_description_comes_from_the_same_table() {
    let xml = model_description3_xml::<Toy>();
    println!("{xml}");
    assert!(xml.contains("fmiVersion=\"3.0\""));
    assert!(xml.contains(&format!(
        "instantiationToken=\"{}\"",
        instantiation_token::<Toy>()
    )));
    assert_ne!(instantiation_token::<Toy>(), guid::<Toy>());
    // Same value references as FMI 2.0; `time` after the table's rows.
    assert!(xml.contains(
        "<Float64 name=\"time\" valueReference=\"4\" description=\"Simulation time\" \
         causality=\"independent\" variability=\"continuous\" unit=\"s\"/>"
    ));
    assert!(xml.contains("<Float64 name=\"force\" valueReference=\"2\""));
    assert!(xml.contains("<Int32 name=\"count\" valueReference=\"3\""));
    // Dependencies by value reference: force (2) on v_rel (1).
    assert!(xml.contains("<Output valueReference=\"2\" dependencies=\"1\"/>"));
    assert!(xml.contains("<Output valueReference=\"3\" dependencies=\"\"/>"));
    // Initial unknowns: force depends on the parameter c (0) and its feedthrough input (1).
    assert!(
        xml.contains("<InitialUnknown valueReference=\"2\" dependencies=\"0 1\"/>"),
        "{xml}"
    );
    assert!(xml.contains("<InitialUnknown valueReference=\"3\" dependencies=\"0\"/>"));
    assert!(xml.contains("<DisplayUnit name=\"kN.s/m\" factor=\"0.001\"/>"));
    assert!(xml.contains("hasEventMode=\"false\""));
    assert!(xml.contains("canSerializeFMUState=\"true\""));
    assert!(!xml.contains("ModelExchange") && !xml.contains("ScheduledExecution"));
    // The token changes with the interface, as the GUID does.
    assert_ne!(instantiation_token::<Toy>(), instantiation_token::<Toy2>());
}

const SHAPE: Selector = Selector {
    type_name: "Shape",
    items: &[
        Item {
            name: "flat",
            description: "",
        },
        Item {
            name: "bump",
            description: "cosine bump",
        },
    ],
};

#[derive(Default)]
struct Chooser {
    shape: i32,
}

impl Describe for Chooser {
    const MODEL_IDENTIFIER: &'static str = "Chooser";
    const DESCRIPTION: &'static str = "selector test";
    const VARIABLES: &'static [Var<Self>] = &[Var::selector_parameter(
        "shape",
        &SHAPE,
        "Road shape.",
        |m: &Chooser| m.shape,
        |m, x| m.shape = x,
    )];
}

#[test]
fn a_selector_is_an_integer_with_its_items_in_range_and_description() {
    // Default 0 is no item: the table check says so.
    let problems = table_problems::<Chooser>();
    assert!(
        problems.iter().any(|p| p.contains("outside [min, max]")),
        "{problems:?}"
    );
    assert_eq!(SHAPE.listing(), "1 = flat; 2 = bump (cosine bump)");
    assert_eq!(
        (SHAPE.value_of("bump"), SHAPE.value_of("hill")),
        (Some(2), None)
    );
    assert_eq!(SHAPE.item(1).map(|it| it.name), Some("flat"));
    assert!(SHAPE.item(0).is_none() && SHAPE.item(3).is_none() && SHAPE.item(-1).is_none());
    let xml = model_description_xml::<Chooser>();
    assert!(
        xml.contains("description=\"Road shape. Items: 1 = flat; 2 = bump (cosine bump)\""),
        "{xml}"
    );
    assert!(
        xml.contains("<Integer min=\"1\" max=\"2\" start=\"0\"/>"),
        "{xml}"
    );
    let html = documentation_html::<Chooser>();
    assert!(
        html.contains("Integer (selector)") && html.contains("0 (?)"),
        "{html}"
    );
}

#[test]
fn fmi3_declares_selectors_as_enumerations() {
    let xml = model_description3_xml::<Chooser>();
    assert!(xml.contains("<EnumerationType name=\"Shape\">"), "{xml}");
    assert!(xml.contains("<Item name=\"flat\" value=\"1\"/>"), "{xml}");
    assert!(xml.contains("<Item name=\"bump\" value=\"2\" description=\"cosine bump\"/>"));
    assert!(
        xml.contains("<Enumeration name=\"shape\" valueReference=\"0\""),
        "{xml}"
    );
    assert!(xml.contains("declaredType=\"Shape\""));
    assert_eq!(Chooser::VARIABLES[0].fmi3_type(), Fmi3Type::Enumeration);
}
