//! XML genome round trips and error reporting.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use snakeswarm_gp::init::ramped_half_and_half;
use snakeswarm_gp::problems::{BenchmarkProblem, SantaFeAnt};
use snakeswarm_gp::{
    Erc, Genome, Limits, Node, PrimitiveSet, Tree, XmlErrorKind, read_genome, write_genome,
};

fn names(n: usize) -> Vec<String> {
    (0..n).map(|i| format!("state{i}")).collect()
}

#[test]
fn round_trip_is_exact_for_random_genomes() {
    for (set, seed) in [
        (common::robot_set(), 1u64),
        (common::mixed_set(), 2),
        (SantaFeAnt::new().primitives().clone(), 3),
    ] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let pop = ramped_half_and_half(&set, &mut rng, 100, 5, 2, 6, &Limits::default());
        for g in &pop {
            let xml = write_genome(g, &set, &names(5));
            let back = read_genome(&xml, &set, &names(5), &Limits::default()).unwrap();
            assert_eq!(&back, g);
            // Writing again gives the same text: the format is canonical.
            assert_eq!(write_genome(&back, &set, &names(5)), xml);
        }
    }
}

#[test]
fn awkward_floats_round_trip_bit_for_bit() {
    let set =
        PrimitiveSet::arithmetic(&["x"], vec![Erc::float("w", -1e308, 1e308)], false).unwrap();
    let mut values = vec![
        0.1 + 0.2,
        1.0 / 3.0,
        -0.0,
        0.0,
        5e-324,
        f64::MIN_POSITIVE,
        1e308,
        -1e308,
        123456789.12345679,
        2.0f64.powi(60),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..500 {
        values
            .push(f64::from_bits(rng.random::<u64>() >> 2) * if rng.random() { 1.0 } else { -1.0 });
    }
    for v in values
        .into_iter()
        .filter(|v| v.is_finite() && v.abs() <= 1e308)
    {
        let t = Tree::from_nodes(vec![Node::Const { erc: 0, value: v }]).unwrap();
        let g = Genome::new(vec![t]);
        let xml = write_genome(&g, &set, &names(1));
        let back = read_genome(&xml, &set, &names(1), &Limits::default()).unwrap();
        let Node::Const { value, .. } = back.trees[0].nodes()[0] else {
            panic!()
        };
        assert_eq!(value.to_bits(), v.to_bits(), "{v:?} via {xml}");
    }
}

#[test]
fn written_document_is_readable_and_indented() {
    let set = common::robot_set();
    let t0 = common::sexpr(&set, "(add lowestPH float:0.25)");
    let t1 = common::sexpr(&set, "(div (mul requests int:42) random)");
    let xml = write_genome(&Genome::new(vec![t0, t1]), &set, &names(2));
    let expected = r#"<?xml version="1.0" encoding="UTF-8"?>
<genome xmlns="urn:snakeswarm:gp:genome:1" trees="2">
  <tree name="state0">
    <add>
      <var name="lowestPH"/>
      <const type="float">0.25</const>
    </add>
  </tree>
  <tree name="state1">
    <div>
      <mul>
        <var name="requests"/>
        <const type="int">42</const>
      </mul>
      <random/>
    </div>
  </tree>
</genome>
"#;
    assert_eq!(xml, expected);
}

const GOOD: &str = r#"<?xml version="1.0"?>
<!-- a comment -->
<genome trees="1">
  <tree name="state0">
    <sub>
      <var name='lowestPH' />
      <const type="int"> 7 </const>
    </sub>
  </tree>
</genome>
"#;

fn read1(xml: &str) -> Result<Genome, snakeswarm_gp::XmlError> {
    read_genome(xml, &common::robot_set(), &names(1), &Limits::default())
}

#[test]
fn lenient_about_whitespace_quotes_comments_and_optional_attributes() {
    let g = read1(GOOD).unwrap();
    assert_eq!(g.trees[0].len(), 3);
    // Comments inside elements, entities and character references are XML too.
    let commented = GOOD
        .replace("<sub>", "<sub><!-- lowestPH - 7 -->")
        .replace(" 7 <", " &#55;<!-- seven --> <")
        .replace("'lowestPH'", "'lowest&#80;H'");
    assert_eq!(read1(&commented).unwrap(), g);
}

/// Each class of malformed document, the line it must be reported on, and a
/// test of the error kind.
#[test]
fn each_malformed_class_gives_a_clear_error_with_its_line() {
    type Check = fn(&XmlErrorKind) -> bool;
    let cases: Vec<(&str, String, usize, Check)> = vec![
        (
            "unknown element",
            GOOD.replace("<sub>", "<pow>").replace("</sub>", "</pow>"),
            5,
            |k| matches!(k, XmlErrorKind::UnknownElement(n) if n == "pow"),
        ),
        (
            "wrong arity",
            GOOD.replace("      <const type=\"int\"> 7 </const>\n", ""),
            5,
            |k| {
                matches!(
                    k,
                    XmlErrorKind::WrongArity {
                        expected: 2,
                        found: 1,
                        ..
                    }
                )
            },
        ),
        (
            "too many children",
            GOOD.replace("<const type=\"int\"> 7 </const>", "<random/><random/>"),
            5,
            |k| {
                matches!(
                    k,
                    XmlErrorKind::WrongArity {
                        expected: 2,
                        found: 3,
                        ..
                    }
                )
            },
        ),
        (
            "constant out of range",
            GOOD.replace("> 7 <", ">101<"),
            7,
            |k| matches!(k, XmlErrorKind::ConstantOutOfRange { .. }),
        ),
        (
            "float constant out of range",
            GOOD.replace("type=\"int\"> 7 <", "type=\"float\">1.5<"),
            7,
            |k| matches!(k, XmlErrorKind::ConstantOutOfRange { .. }),
        ),
        (
            "fractional integer",
            GOOD.replace("> 7 <", ">7.5<"),
            7,
            |k| matches!(k, XmlErrorKind::BadConstant(_)),
        ),
        ("not a number", GOOD.replace("> 7 <", ">seven<"), 7, |k| {
            matches!(k, XmlErrorKind::BadConstant(_))
        }),
        (
            "NaN",
            GOOD.replace("type=\"int\"> 7 <", "type=\"float\">NaN<"),
            7,
            |k| matches!(k, XmlErrorKind::BadConstant(_)),
        ),
        (
            "unknown variable",
            GOOD.replace("lowestPH", "highestPH"),
            6,
            |k| matches!(k, XmlErrorKind::UnknownVariable(_)),
        ),
        (
            "unknown constant type",
            GOOD.replace("type=\"int\"", "type=\"complex\""),
            7,
            |k| matches!(k, XmlErrorKind::UnknownConstantType(_)),
        ),
        (
            "missing attribute",
            GOOD.replace(" name='lowestPH'", ""),
            6,
            |k| matches!(k, XmlErrorKind::MissingAttribute { .. }),
        ),
        (
            "unexpected attribute",
            GOOD.replace("<sub>", "<sub colour=\"red\">"),
            5,
            |k| matches!(k, XmlErrorKind::UnexpectedAttribute { .. }),
        ),
        ("mismatched tag", GOOD.replace("</sub>", "</add>"), 8, |k| {
            matches!(k, XmlErrorKind::Syntax(_))
        }),
        (
            "truncated document",
            GOOD[..GOOD.find("</tree>").unwrap()].to_string(),
            9,
            |k| matches!(k, XmlErrorKind::Syntax(_)),
        ),
        ("stray text", GOOD.replace("<sub>", "<sub>hello"), 5, |k| {
            matches!(k, XmlErrorKind::UnexpectedText(_))
        }),
        (
            "wrong tree name",
            GOOD.replace("state0", "state9"),
            4,
            |k| matches!(k, XmlErrorKind::TreeMismatch(_)),
        ),
        (
            "trees attribute disagrees",
            GOOD.replace("trees=\"1\"", "trees=\"2\""),
            3,
            |k| matches!(k, XmlErrorKind::TreeMismatch(_)),
        ),
        (
            "foreign namespace",
            GOOD.replace("<genome ", "<genome xmlns=\"urn:other\" "),
            3,
            |k| matches!(k, XmlErrorKind::Namespace(_)),
        ),
        ("wrong root", GOOD.replace("genome", "organism"), 3, |k| {
            matches!(k, XmlErrorKind::UnknownElement(_))
        }),
        (
            "doctype",
            GOOD.replace("<!-- a comment -->", "<!DOCTYPE genome>"),
            2,
            |k| matches!(k, XmlErrorKind::Syntax(_)),
        ),
        (
            "bad entity",
            GOOD.replace("lowestPH", "low&bogus;"),
            6,
            |k| matches!(k, XmlErrorKind::Syntax(_)),
        ),
        (
            "function not in set",
            GOOD.replace("<var name='lowestPH' />", "<tick/>"),
            6,
            |k| matches!(k, XmlErrorKind::UnknownElement(_)),
        ),
    ];
    for (what, doc, line, check) in cases {
        let e = read1(&doc).expect_err(what);
        assert_eq!(e.line, line, "{what}: {e}");
        assert!(check(&e.kind), "{what}: unexpected {e}");
        assert!(e.to_string().starts_with(&format!("line {line}: ")), "{e}");
    }
}

#[test]
fn too_deep_and_too_large_are_reported() {
    let set = common::robot_set();
    let mut doc = String::from("<genome>\n<tree name=\"state0\">\n");
    for _ in 0..30 {
        doc.push_str("<add><var name=\"requests\"/>\n");
    }
    doc.push_str("<random/>");
    for _ in 0..30 {
        doc.push_str("</add>");
    }
    doc.push_str("\n</tree>\n</genome>\n");
    let limits = Limits::default();
    let e = read_genome(&doc, &set, &names(1), &limits).unwrap_err();
    assert_eq!(e.kind, XmlErrorKind::TooDeep(17));
    assert_eq!(e.line, 2 + 18);
    let small = Limits {
        max_depth: 100,
        max_nodes: 10,
    };
    let e = read_genome(&doc, &set, &names(1), &small).unwrap_err();
    assert_eq!(e.kind, XmlErrorKind::TooManyNodes(10));
    // Within the limits the same document reads.
    let big = Limits {
        max_depth: 40,
        max_nodes: 100,
    };
    assert_eq!(
        read_genome(&doc, &set, &names(1), &big).unwrap().trees[0].depth(),
        30
    );
}

#[test]
fn never_panics_on_mangled_input() {
    let set = common::robot_set();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let pop = ramped_half_and_half(&set, &mut rng, 20, 2, 2, 4, &Limits::default());
    let limits = Limits::default();
    for (i, g) in pop.iter().enumerate() {
        let xml = write_genome(g, &set, &names(2));
        let bytes = xml.as_bytes();
        for k in 0..60 {
            let mut rng = ChaCha8Rng::seed_from_u64((i * 1000 + k) as u64);
            let mut b = bytes.to_vec();
            match k % 4 {
                0 => b.truncate(rng.random_range(0..b.len())),
                1 => {
                    let p = rng.random_range(0..b.len());
                    b[p] = b"<>/=\"'& ax1.-"[rng.random_range(0..13)];
                }
                2 => {
                    let p = rng.random_range(0..b.len());
                    let q = rng.random_range(p..b.len());
                    b.drain(p..q);
                }
                _ => {
                    let p = rng.random_range(0..b.len());
                    let q = rng.random_range(0..b.len());
                    let chunk = b[q..(q + 20).min(b.len())].to_vec();
                    b.splice(p..p, chunk);
                }
            }
            let text = String::from_utf8_lossy(&b);
            // Either it still reads (and then as a valid genome) or it errs.
            if let Ok(g) = read_genome(&text, &set, &names(2), &limits) {
                g.validate(&set, &limits).unwrap();
            }
        }
    }
    for junk in [
        "",
        "<",
        "<genome",
        "<genome>",
        "</genome>",
        "<genome><tree name=\"state0\"></tree></genome>",
        "&",
        "<genome x=>",
    ] {
        assert!(
            read_genome(junk, &set, &names(1), &limits).is_err(),
            "{junk}"
        );
    }
}

#[test]
fn tree_names_with_markup_are_escaped() {
    let set = common::robot_set();
    let g = Genome::new(vec![common::sexpr(&set, "random")]);
    let odd = vec!["a<b&\"c'".to_string()];
    let xml = write_genome(&g, &set, &odd);
    assert_eq!(
        read_genome(&xml, &set, &odd, &Limits::default()).unwrap(),
        g
    );
}
