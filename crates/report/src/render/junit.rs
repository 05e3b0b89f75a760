//! `--format junit`: JUnit XML, the test report most CI systems read (GitLab, Jenkins, GitHub
//! test-reporter actions, Azure Pipelines).
//!
//! There is no single JUnit XML standard; this follows the common subset those readers share
//! (Ant's `junit` task, as Jenkins and pytest write it):
//!
//! - One `<testsuite name="EX">` per report, with `tests`, `failures`, `errors` (always 0: a
//!   harness failure exits 2 without a report), `skipped` and `time` (the report's
//!   `timings.total_ms`, in seconds). Several reports (`check --all`) are wrapped in
//!   `<testsuites name="shader-kata">` with the same counts summed; one report is the root itself.
//! - The suite's `<properties>`: `title`, `submission`, `passed`, `score`, `max_score`, and
//!   `adapter`, `build_ms`, `run_ms`.
//! - One `<testcase classname="EX" name="CHECK">` per check, `CHECK` the stable check name
//!   (`scene:triangle`), so CI history follows a check across runs. No per-case `time`: the
//!   report times phases, not checks.
//! - The case's `<properties>` (pytest's place for them, first in the case): `title`, `score`,
//!   `max_score`, `hidden` when it is a hidden-variant check, `diagnosis` when one was found,
//!   each metric as `metric:NAME`, each image as `artifact:KIND` (a path a CI job can upload).
//! - `<failure message="…" type="DIAGNOSIS">` for a failed check: `message` is the first line of
//!   the check's message (at most [`MESSAGE_ATTRIBUTE_CHARS`] characters), `type` its diagnosis
//!   code or `fail`, and the element's text the check's message, diagnostics and hints
//!   ([`cap::check_body`]), capped at [`cap::MAX_CHECK_OUTPUT_CHARS`].
//! - `<skipped message="…"/>` for a check that did not run, with the reason.
//!
//! Escaping is done here ([`escape_text`], [`escape_attribute`]). XML 1.0 cannot carry most
//! control characters at all, not even as character references, and students' panic messages and
//! wgpu errors can hold them (ANSI colours, NUL): each is replaced by its visible Unicode
//! "control picture" (ESC becomes `␛`), and the non-characters U+FFFE and U+FFFF by U+FFFD.

use super::cap;
use crate::report::{CheckResult, GradeReport, Verdict};
use std::fmt::Write;

/// The longest `message` attribute of a `<failure>` or `<skipped>`: readers show it as a one-line
/// summary; the full text is the element's content.
pub const MESSAGE_ATTRIBUTE_CHARS: usize = 200;

/// Renders the reports: a `<testsuite>` for one, a `<testsuites>` around several.
pub fn render(reports: &[GradeReport]) -> String {
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    if let [report] = reports {
        write_suite(&mut out, report, "");
        return out;
    }
    let counts = reports
        .iter()
        .map(Counts::of)
        .fold(Counts::default(), Counts::add);
    let total_ms: u64 = reports.iter().map(|r| r.timings.total_ms).sum();
    let _ = writeln!(
        out,
        "<testsuites name=\"shader-kata\" tests=\"{}\" failures=\"{}\" errors=\"0\" skipped=\"{}\" time=\"{}\">",
        counts.tests,
        counts.failures,
        counts.skipped,
        seconds(total_ms)
    );
    for report in reports {
        write_suite(&mut out, report, "  ");
    }
    out.push_str("</testsuites>\n");
    out
}

/// Checks by outcome, for the suite attributes.
#[derive(Debug, Default, Clone, Copy)]
struct Counts {
    tests: usize,
    failures: usize,
    skipped: usize,
}

impl Counts {
    fn of(report: &GradeReport) -> Counts {
        let count = |verdict| {
            report
                .checks
                .iter()
                .filter(|c| c.verdict == verdict)
                .count()
        };
        Counts {
            tests: report.checks.len(),
            failures: count(Verdict::Fail),
            skipped: count(Verdict::Skipped),
        }
    }

    fn add(self, other: Counts) -> Counts {
        Counts {
            tests: self.tests + other.tests,
            failures: self.failures + other.failures,
            skipped: self.skipped + other.skipped,
        }
    }
}

fn write_suite(out: &mut String, report: &GradeReport, indent: &str) {
    let counts = Counts::of(report);
    let _ = writeln!(
        out,
        "{indent}<testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"0\" skipped=\"{}\" time=\"{}\">",
        escape_attribute(&report.exercise),
        counts.tests,
        counts.failures,
        counts.skipped,
        seconds(report.timings.total_ms)
    );
    let mut properties = vec![
        ("title".to_string(), report.title.clone()),
        ("submission".to_string(), report.submission.clone()),
        ("passed".to_string(), report.passed.to_string()),
        ("score".to_string(), number(report.score)),
        ("max_score".to_string(), number(report.max_score)),
    ];
    if let Some(adapter) = &report.adapter {
        properties.push((
            "adapter".to_string(),
            format!("{}, {}", adapter.name, adapter.driver_info),
        ));
    }
    properties.push(("build_ms".to_string(), report.timings.build_ms.to_string()));
    properties.push(("run_ms".to_string(), report.timings.run_ms.to_string()));
    let inner = format!("{indent}  ");
    write_properties(out, &properties, &inner);
    for check in &report.checks {
        write_case(out, report, check, &inner);
    }
    let _ = writeln!(out, "{indent}</testsuite>");
}

fn write_case(out: &mut String, report: &GradeReport, check: &CheckResult, indent: &str) {
    let _ = writeln!(
        out,
        "{indent}<testcase classname=\"{}\" name=\"{}\">",
        escape_attribute(&report.exercise),
        escape_attribute(&check.name.to_string())
    );
    let mut properties = vec![
        ("title".to_string(), check.title.clone()),
        ("score".to_string(), number(check.score)),
        ("max_score".to_string(), number(check.max_score)),
    ];
    if check.hidden {
        properties.push(("hidden".to_string(), "true".to_string()));
    }
    if let Some(diagnosis) = &check.diagnosis {
        properties.push(("diagnosis".to_string(), diagnosis.to_string()));
    }
    for metric in &check.metrics {
        properties.push((format!("metric:{}", metric.name), number(metric.value)));
    }
    for artifact in &check.artifacts {
        properties.push((format!("artifact:{}", artifact.kind), artifact.path.clone()));
    }
    let inner = format!("{indent}  ");
    write_properties(out, &properties, &inner);
    let summary = escape_attribute(&cap::first_line(&check.message, MESSAGE_ATTRIBUTE_CHARS));
    match check.verdict {
        Verdict::Pass => {}
        Verdict::Fail => {
            let kind = check.diagnosis.as_ref().map_or("fail", |d| d.as_str());
            let _ = writeln!(
                out,
                "{inner}<failure message=\"{summary}\" type=\"{}\">{}</failure>",
                escape_attribute(kind),
                escape_text(&cap::capped_check_body(check))
            );
        }
        Verdict::Skipped => {
            let _ = writeln!(out, "{inner}<skipped message=\"{summary}\"/>");
        }
    }
    let _ = writeln!(out, "{indent}</testcase>");
}

fn write_properties(out: &mut String, properties: &[(String, String)], indent: &str) {
    let _ = writeln!(out, "{indent}<properties>");
    for (name, value) in properties {
        let _ = writeln!(
            out,
            "{indent}  <property name=\"{}\" value=\"{}\"/>",
            escape_attribute(name),
            escape_attribute(value)
        );
    }
    let _ = writeln!(out, "{indent}</properties>");
}

/// Milliseconds as JUnit's seconds with three decimals.
fn seconds(ms: u64) -> String {
    format!("{}.{:03}", ms / 1000, ms % 1000)
}

/// A score or metric: integers without a fraction, others as Rust prints them (shortest exact).
fn number(value: f64) -> String {
    if value.fract() == 0.0 && value.abs() < 1e15 {
        format!("{value:.0}")
    } else {
        value.to_string()
    }
}

/// Text content: `&` and `<` must be escaped, `>` is (so `]]>` cannot appear), and characters
/// XML cannot hold are replaced ([`xml_char`]). Tabs, newlines and carriage returns stay.
pub fn escape_text(text: &str) -> String {
    escape(text, false)
}

/// An attribute value in double quotes: as text, plus both quotes, and tabs, newlines and
/// carriage returns as character references (a parser would otherwise normalise them to spaces).
pub fn escape_attribute(text: &str) -> String {
    escape(text, true)
}

fn escape(text: &str, attribute: bool) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' if attribute => out.push_str("&quot;"),
            '\'' if attribute => out.push_str("&apos;"),
            '\t' if attribute => out.push_str("&#9;"),
            '\n' if attribute => out.push_str("&#10;"),
            '\r' if attribute => out.push_str("&#13;"),
            '\t' | '\n' => out.push(c),
            // A raw CR in text would be read back as a newline (end-of-line handling).
            '\r' => out.push_str("&#13;"),
            c => out.push(xml_char(c)),
        }
    }
    out
}

/// `c` if XML 1.0 allows it (`Char ::= #x9 | #xA | #xD | [#x20-#xD7FF] | [#xE000-#xFFFD] |
/// [#x10000-#x10FFFF]`; Rust strings hold no surrogates), else a visible stand-in: C0 controls
/// become their control pictures (U+2400..U+241F), U+FFFE and U+FFFF become U+FFFD.
fn xml_char(c: char) -> char {
    match c {
        '\u{0}'..='\u{1f}' => char::from_u32(0x2400 + c as u32).expect("control picture"),
        '\u{fffe}' | '\u{ffff}' => '\u{fffd}',
        c => c,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::test_reports::{self, failing, long_message, passing, with_hidden};
    use xml::{parse, Element};

    #[test]
    fn junit_passing_report_is_one_suite_without_failures() {
        let root = parse(&render(&[passing()]));
        assert_eq!(root.name, "testsuite");
        assert_eq!(root.attr("name"), "ex2");
        assert_eq!(root.attr("tests"), "3");
        assert_eq!(root.attr("failures"), "0");
        assert_eq!(root.attr("errors"), "0");
        assert_eq!(root.attr("skipped"), "0");
        assert_eq!(root.attr("time"), "1.500");
        let suite_props = properties(root.child("properties"));
        assert!(suite_props.contains(&("score".into(), "10".into())));
        assert!(suite_props.contains(&("max_score".into(), "10".into())));
        assert!(suite_props.contains(&("passed".into(), "true".into())));
        let cases = root.children("testcase");
        assert_eq!(cases.len(), 3);
        assert_eq!(cases[2].attr("classname"), "ex2");
        assert_eq!(cases[2].attr("name"), "scene:triangle");
        assert!(cases.iter().all(|c| c.children("failure").is_empty()));
        let scene_props = properties(cases[2].child("properties"));
        assert!(scene_props.contains(&("metric:ssim".into(), "0.9991".into())));
    }

    #[test]
    fn junit_failing_report_has_failures_skips_and_scores() {
        let root = parse(&render(&[failing()]));
        assert_eq!(root.attr("tests"), "5");
        assert_eq!(root.attr("failures"), "2");
        assert_eq!(root.attr("skipped"), "1");
        assert_eq!(root.attr("time"), "0.700");
        let cases = root.children("testcase");
        let wgsl = cases[1].child("failure");
        assert_eq!(
            wgsl.attr("message"),
            "naga found 2 problems in shader.wgsl."
        );
        assert_eq!(wgsl.attr("type"), "fail");
        let text = wgsl.text();
        assert!(
            text.contains("shader.wgsl:3:9: unknown type `vec5`"),
            "{text}"
        );
        assert!(text.contains("  ┌─ shader.wgsl:7:2\n"), "{text}");
        let scene = &cases[3];
        assert_eq!(scene.child("failure").attr("type"), "ignores_time");
        let props = properties(scene.child("properties"));
        for expected in [
            ("score", "0"),
            ("max_score", "5"),
            ("diagnosis", "ignores_time"),
            ("metric:ssim_threshold", "0.95"),
            (
                "artifact:difference",
                "target/kata/out/ex3/t0-difference.png",
            ),
        ] {
            assert!(
                props.contains(&(expected.0.into(), expected.1.into())),
                "{expected:?} in {props:?}"
            );
        }
        let skipped = cases[4].child("skipped");
        assert_eq!(
            skipped.attr("message"),
            "Not run: shader.wgsl is not valid WGSL."
        );
        assert!(cases[4].children("failure").is_empty());
    }

    #[test]
    fn junit_marks_hidden_checks() {
        let root = parse(&render(&[with_hidden()]));
        let cases = root.children("testcase");
        let props = properties(cases[3].child("properties"));
        assert!(props.contains(&("hidden".into(), "true".into())));
        assert!(!properties(cases[2].child("properties"))
            .iter()
            .any(|(n, _)| n == "hidden"));
    }

    #[test]
    fn junit_failure_text_is_capped_and_message_is_one_short_line() {
        let root = parse(&render(&[long_message()]));
        let failure = root.children("testcase")[0].child("failure");
        assert!(
            failure.text().ends_with("more characters)"),
            "{}",
            failure.text()
        );
        assert_eq!(
            failure.attr("message").chars().count(),
            MESSAGE_ATTRIBUTE_CHARS
        );
        assert!(failure.attr("message").ends_with('…'));
    }

    #[test]
    fn junit_escapes_markup_quotes_and_control_characters() {
        let xml = render(&[test_reports::special_characters()]);
        let root = parse(&xml);
        assert_eq!(root.attr("name"), "ex&<1>");
        let case = &root.children("testcase")[0];
        assert_eq!(case.attr("name"), "scene:<&>\"'");
        let props = properties(case.child("properties"));
        assert!(props.contains(&("title".into(), format!("title {}", test_reports::SPECIAL))));
        assert!(props.contains(&(
            "artifact:actual".into(),
            "target/kata/out/a&b/\"x\".png".into()
        )));
        let failure = case.child("failure");
        assert_eq!(
            failure.attr("message"),
            format!("message {}", test_reports::SPECIAL)
        );
        let text = failure.text();
        assert!(text.contains(test_reports::SPECIAL), "{text}");
        assert!(text.contains("src/<main>.rs:1: diagnostic"), "{text}");
        // Controls become pictures; tab and CR survive; U+FFFE becomes U+FFFD.
        assert!(
            text.contains("NUL \u{2400} ESC \u{241b}[31mred\u{241b}[0m BEL \u{2407} tab \t CR \r VT \u{240b} end \u{fffd}"),
            "{text:?}"
        );
        let suite_props = properties(root.child("properties"));
        assert!(suite_props.contains(&("submission".into(), "/tmp/it's here".into())));
    }

    #[test]
    fn junit_attribute_newlines_survive_as_references() {
        assert_eq!(escape_attribute("a\nb\tc\rd"), "a&#10;b&#9;c&#13;d");
        assert_eq!(escape_text("a\nb\tc\rd"), "a\nb\tc&#13;d");
        assert_eq!(escape_text("]]>"), "]]&gt;");
        assert_eq!(escape_attribute("<\"'&>"), "&lt;&quot;&apos;&amp;&gt;");
    }

    #[test]
    fn junit_several_reports_are_testsuites() {
        let root = parse(&render(&[passing(), failing()]));
        assert_eq!(root.name, "testsuites");
        assert_eq!(root.attr("tests"), "8");
        assert_eq!(root.attr("failures"), "2");
        assert_eq!(root.attr("skipped"), "1");
        assert_eq!(root.attr("time"), "2.200");
        let suites = root.children("testsuite");
        assert_eq!(suites.len(), 2);
        assert_eq!(suites[1].attr("name"), "ex3");
        assert_eq!(suites[1].children("testcase")[1].attr("classname"), "ex3");
    }

    #[test]
    fn junit_snapshot() {
        insta::assert_snapshot!("junit_failing", render(&[failing()]));
    }

    fn properties(element: &Element) -> Vec<(String, String)> {
        element
            .children("property")
            .iter()
            .map(|p| (p.attr("name").to_string(), p.attr("value").to_string()))
            .collect()
    }

    /// A deliberately strict little XML reader for the tests: it accepts the subset this format
    /// writes (declaration, elements, attributes in double quotes, text, the five entities and
    /// numeric references) and panics on anything malformed: unbalanced or mismatched tags, a raw
    /// `<` or `&` in text or attributes, a raw `"` in an attribute, a character XML 1.0 forbids,
    /// a duplicate attribute, text outside the root.
    mod xml {
        #[derive(Debug)]
        pub struct Element {
            pub name: String,
            attrs: Vec<(String, String)>,
            children: Vec<Node>,
        }

        #[derive(Debug)]
        enum Node {
            Element(Element),
            Text(String),
        }

        impl Element {
            pub fn attr(&self, name: &str) -> &str {
                self.attrs
                    .iter()
                    .find(|(n, _)| n == name)
                    .map(|(_, v)| v.as_str())
                    .unwrap_or_else(|| panic!("<{}> has no attribute {name}", self.name))
            }

            pub fn children(&self, name: &str) -> Vec<&Element> {
                self.children
                    .iter()
                    .filter_map(|n| match n {
                        Node::Element(e) if e.name == name => Some(e),
                        _ => None,
                    })
                    .collect()
            }

            pub fn child(&self, name: &str) -> &Element {
                let found = self.children(name);
                assert_eq!(found.len(), 1, "one <{name}> in <{}>", self.name);
                found[0]
            }

            pub fn text(&self) -> String {
                self.children
                    .iter()
                    .filter_map(|n| match n {
                        Node::Text(t) => Some(t.as_str()),
                        Node::Element(_) => None,
                    })
                    .collect()
            }
        }

        fn allowed(c: char) -> bool {
            matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{d7ff}' | '\u{e000}'..='\u{fffd}' | '\u{10000}'..)
        }

        fn is_name_char(c: char) -> bool {
            c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | ':')
        }

        struct Reader<'a> {
            rest: &'a str,
        }

        impl Reader<'_> {
            fn eat(&mut self, prefix: &str) -> bool {
                match self.rest.strip_prefix(prefix) {
                    Some(rest) => {
                        self.rest = rest;
                        true
                    }
                    None => false,
                }
            }

            fn expect(&mut self, prefix: &str) {
                assert!(self.eat(prefix), "expected {prefix:?} at {:?}", self.head());
            }

            fn head(&self) -> String {
                self.rest.chars().take(40).collect()
            }

            fn skip_space(&mut self) {
                self.rest = self.rest.trim_start_matches([' ', '\n', '\t', '\r']);
            }

            fn name(&mut self) -> String {
                let end = self
                    .rest
                    .find(|c: char| !is_name_char(c))
                    .unwrap_or(self.rest.len());
                assert!(end > 0, "expected a name at {:?}", self.head());
                let (name, rest) = self.rest.split_at(end);
                self.rest = rest;
                name.to_string()
            }

            /// Characters up to `end` (not included), with references decoded.
            fn decoded_until(&mut self, end: char, forbidden: &[char]) -> String {
                let mut out = String::new();
                loop {
                    let c = self
                        .rest
                        .chars()
                        .next()
                        .unwrap_or_else(|| panic!("unterminated, expected {end:?}"));
                    if c == end {
                        return out;
                    }
                    assert!(allowed(c), "character {c:?} is not allowed in XML 1.0");
                    assert!(!forbidden.contains(&c), "raw {c:?} at {:?}", self.head());
                    self.rest = &self.rest[c.len_utf8()..];
                    if c == '&' {
                        let semi = self.rest.find(';').expect("reference ends with ;");
                        let reference = &self.rest[..semi];
                        self.rest = &self.rest[semi + 1..];
                        let decoded = match reference {
                            "amp" => '&',
                            "lt" => '<',
                            "gt" => '>',
                            "quot" => '"',
                            "apos" => '\'',
                            r => {
                                let code = r
                                    .strip_prefix("#x")
                                    .map(|h| u32::from_str_radix(h, 16))
                                    .or_else(|| r.strip_prefix('#').map(|d| d.parse()))
                                    .unwrap_or_else(|| panic!("unknown entity &{r};"))
                                    .expect("numeric reference");
                                let c = char::from_u32(code).expect("a char");
                                assert!(allowed(c), "&#{code}; is not allowed in XML 1.0");
                                c
                            }
                        };
                        out.push(decoded);
                    } else if c == '\r' {
                        // End-of-line handling: a raw CR reads as a newline.
                        out.push('\n');
                    } else {
                        out.push(c);
                    }
                }
            }

            fn element(&mut self) -> Element {
                self.expect("<");
                let name = self.name();
                let mut attrs: Vec<(String, String)> = Vec::new();
                loop {
                    let before = self.rest.len();
                    self.skip_space();
                    if self.eat("/>") {
                        return Element {
                            name,
                            attrs,
                            children: Vec::new(),
                        };
                    }
                    if self.eat(">") {
                        break;
                    }
                    assert!(self.rest.len() < before, "space before an attribute");
                    let attr = self.name();
                    self.expect("=\"");
                    let raw_value = self.decoded_until('"', &['<', '\n', '\t']);
                    self.expect("\"");
                    assert!(
                        attrs.iter().all(|(n, _)| n != &attr),
                        "duplicate attribute {attr}"
                    );
                    attrs.push((attr, raw_value));
                }
                let mut children = Vec::new();
                loop {
                    if self.eat("</") {
                        let closing = self.name();
                        assert_eq!(closing, name, "mismatched closing tag");
                        self.skip_space();
                        self.expect(">");
                        return Element {
                            name,
                            attrs,
                            children,
                        };
                    }
                    if self.rest.starts_with('<') {
                        children.push(Node::Element(self.element()));
                    } else {
                        let text = self.decoded_until('<', &['>']);
                        children.push(Node::Text(text));
                    }
                }
            }
        }

        /// Parses a whole document: the declaration, one root element, nothing after it.
        pub fn parse(document: &str) -> Element {
            let mut reader = Reader { rest: document };
            reader.expect("<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
            reader.skip_space();
            let root = reader.element();
            reader.skip_space();
            assert!(
                reader.rest.is_empty(),
                "content after the root: {:?}",
                reader.head()
            );
            root
        }
    }
}
