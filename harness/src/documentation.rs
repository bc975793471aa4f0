//! The page each packed FMU carries as `documentation/index.html` (the entry point FMI 2.0
//! §2.3 gives an FMU's documentation), with the licence texts beside it in
//! `documentation/licenses/` (`crate::licenses`): an `.fmu` travels alone, into tools that show
//! this page, and its user should find there what the model is, its variables with their
//! units, and its licence.
//!
//! The page is made from what the rest of the project already keeps in step with the code: the
//! FMU's model description (inputs, outputs and locals) and its section of `docs/parameters.md`, whose
//! parameter tables a test regenerates from the variable tables.

use crate::model_description::{Causality, ModelDescription, VarType};
use fmi2_export::logging::readable;
use pulldown_cmark::{Event, HeadingLevel, Options, Parser, Tag, TagEnd};
use quick_xml::escape::escape;
use std::fmt::Write as _;

/// `docs/parameters.md`: one `## <modelIdentifier> (...)` section per FMU.
const PARAMETERS_MD: &str = include_str!("../../docs/parameters.md");

/// The body of `docs/parameters.md`'s section for `model_identifier`, without its heading, or
/// `None` if it has none.
fn parameters_section(model_identifier: &str) -> Option<&'static str> {
    let heading = format!("\n## {model_identifier} (");
    let start = PARAMETERS_MD.find(&heading)? + heading.len();
    let body = &PARAMETERS_MD[start..];
    let body = &body[body.find('\n')? + 1..];
    Some(body.find("\n## ").map_or(body, |end| &body[..end]))
}

/// One level up, so the section's `###` become the page's `<h2>` under its `<h1>`.
fn raised(level: HeadingLevel) -> HeadingLevel {
    match level {
        HeadingLevel::H1 | HeadingLevel::H2 => HeadingLevel::H1,
        HeadingLevel::H3 => HeadingLevel::H2,
        HeadingLevel::H4 => HeadingLevel::H3,
        HeadingLevel::H5 => HeadingLevel::H4,
        HeadingLevel::H6 => HeadingLevel::H5,
    }
}

/// Markdown (with GitHub's tables) to HTML, headings raised one level.
fn markdown_html(markdown: &str) -> String {
    let events = Parser::new_ext(markdown, Options::ENABLE_TABLES).map(|event| match event {
        Event::Start(Tag::Heading {
            level,
            id,
            classes,
            attrs,
        }) => Event::Start(Tag::Heading {
            level: raised(level),
            id,
            classes,
            attrs,
        }),
        Event::End(TagEnd::Heading(level)) => Event::End(TagEnd::Heading(raised(level))),
        other => other,
    });
    let mut html = String::new();
    pulldown_cmark::html::push_html(&mut html, events);
    html
}

/// An attribute's text as a table cell, `–` when the XML has none.
fn cell(text: Option<&str>) -> String {
    text.map_or_else(|| "–".to_owned(), |t| escape(t).into_owned())
}

/// The table of the variables of one causality: name, unit, start value, the range the XML
/// declares (inclusive, as FMI 2.0's `min` and `max`, every digit: an FMU refuses a value
/// outside it, or saturates there as the plant's inputs do) and description.
fn variable_table(html: &mut String, md: &ModelDescription, causality: Causality) {
    html.push_str(
        "<table>\n<thead><tr><th>name</th><th>unit</th><th>start</th><th>range</th><th>meaning</th></tr></thead>\n<tbody>\n",
    );
    for v in md.with_causality(causality) {
        let unit = match (&v.unit, &v.display_unit) {
            (Some(u), Some(d)) if u != d => format!("{} (shown in {})", escape(u), escape(d)),
            (u, _) => cell(u.as_deref()),
        };
        // Six significant digits, as the parameter tables below show them (the XML has the
        // exact value).
        let start = match (v.ty, v.start.as_deref().map(str::parse::<f64>)) {
            (VarType::Real, Some(Ok(x))) => readable(x),
            _ => cell(v.start.as_deref()),
        };
        let range = match (v.min.as_deref(), v.max.as_deref()) {
            (None, None) => "–".to_owned(),
            (lo, hi) => format!(
                "[{}, {}]",
                escape(lo.unwrap_or("-inf")),
                escape(hi.unwrap_or("inf"))
            ),
        };
        let _ = writeln!(
            html,
            "<tr><td><code>{}</code></td><td>{unit}</td><td>{start}</td><td>{range}</td><td>{}</td></tr>",
            escape(&v.name),
            cell(v.description.as_deref()),
        );
    }
    html.push_str("</tbody>\n</table>\n");
}

/// The whole `documentation/index.html` of the FMU `md` describes.
pub fn index_html(md: &ModelDescription, platforms: &[&str]) -> String {
    let name = escape(&md.model_name);
    let mut html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\" />\n\
         <title>{name}</title>\n<style>\
         body {{ font-family: sans-serif; max-width: 60em; margin: auto; padding: 1em; }}\n\
         table {{ border-collapse: collapse; }}\n\
         th, td {{ border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }}\
         </style>\n</head>\n<body>\n<h1>{name}</h1>\n"
    );
    if let Some(description) = &md.description {
        let _ = writeln!(
            html,
            "<p>{}.</p>",
            escape(description.trim_end_matches('.'))
        );
    }
    let _ = writeln!(
        html,
        "<p>An FMI 2.0 Co-Simulation FMU of <strong>ghv-fmi</strong>, the flight-control design \
         of Yan, <em>Adaptive Pole Assignment Control for Generic Elastic Hypersonic Vehicle</em> \
         (equation numbers below are the paper's), with binaries for {}. \
         Version {}, generated by {}, GUID <code>{}</code>.</p>",
        platforms
            .iter()
            .map(|p| format!("<code>{}</code>", escape(*p)))
            .collect::<Vec<_>>()
            .join(", "),
        cell(md.version.as_deref()),
        cell(md.generation_tool.as_deref()),
        escape(&md.guid),
    );
    if let Some(de) = md.default_experiment {
        let time = |t: Option<f64>| t.map_or_else(|| "–".to_owned(), |t| format!("{t} s"));
        let _ = writeln!(
            html,
            "<p>Default experiment: from {} to {}, communication step {}.</p>",
            time(de.start_time),
            time(de.stop_time),
            time(de.step_size),
        );
    }
    html.push_str(
        "<p>Units are SI; an angle is set and read in rad (tools that read \
         <code>displayUnit</code> show it in deg). Start values are shown to six significant \
         digits (the model description has them exactly). A range is the model description's \
         <code>min</code> and <code>max</code>, both included as FMI 2.0 has them, every \
         digit: an excluded bound is declared as the nearest value inside it (the smallest \
         normal number, 2.2250738585072014e-308, for an excluded 0), where the parameter \
         tables below write an open interval such as <code>(0, 11186)</code>. Files and \
         <code>ghv</code> commands named below are those of the ghv-fmi repository this FMU was built from.</p>\n",
    );
    for (causality, heading) in [
        (Causality::Input, "Inputs"),
        (Causality::Output, "Outputs"),
        (
            Causality::Local,
            "Local variables (read-only, for inspection)",
        ),
    ] {
        if md.with_causality(causality).next().is_some() {
            let _ = writeln!(html, "<h2>{heading}</h2>");
            variable_table(&mut html, md, causality);
        }
    }
    if let Some(section) = parameters_section(&md.model_identifier) {
        html.push_str(&markdown_html(section));
    }
    html.push_str(
        "<h2>Licence</h2>\n<p>Licensed under either of the MIT licence \
         (<a href=\"licenses/LICENSE-MIT.txt\">licenses/LICENSE-MIT.txt</a>) or the Apache \
         License, Version 2.0 (<a href=\"licenses/LICENSE-APACHE.txt\">\
         licenses/LICENSE-APACHE.txt</a>), at your option. The crates compiled into the \
         library, each under its own licence, are listed in \
         <a href=\"licenses/license.txt\">licenses/license.txt</a>, with their licence files \
         beside it.</p>\n</body>\n</html>\n",
    );
    html
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pack::{CONTROLLER, PLANT};

    fn description(xml: &str) -> ModelDescription {
        ModelDescription::parse(xml).unwrap()
    }

    /// The page is well-formed markup (every element closed, as an XML parser checks) once
    /// the HTML5 doctype, which is no XML, is set aside.
    fn assert_well_formed(html: &str) {
        let body = html.strip_prefix("<!DOCTYPE html>\n").unwrap();
        let mut reader = quick_xml::Reader::from_str(body);
        reader.config_mut().check_end_names = true;
        let mut depth = 0i32;
        loop {
            match reader.read_event() {
                Ok(quick_xml::events::Event::Start(_)) => depth += 1,
                Ok(quick_xml::events::Event::End(_)) => depth -= 1,
                Ok(quick_xml::events::Event::Eof) => break,
                Ok(_) => {}
                Err(e) => panic!("at byte {}: {e}", reader.buffer_position()),
            }
        }
        assert_eq!(depth, 0);
    }

    #[test]
    fn each_fmu_page_names_every_variable_its_description_declares() {
        for p in [PLANT, CONTROLLER] {
            let md = description(p.xml);
            let html = index_html(&md, &["linux64"]);
            for v in &md.variables {
                let shown = format!("<code>{}</code>", v.name);
                assert!(
                    html.contains(&shown),
                    "{}: {} missing",
                    p.model_identifier,
                    v.name
                );
            }
            // An input's declared range is on its row, every digit: the FMU refuses values
            // outside it or saturates there (the commands' envelope, the throttle's [0, 1]).
            let mut ranged = 0;
            for v in md.with_causality(Causality::Input) {
                if let (Some(lo), Some(hi)) = (&v.min, &v.max) {
                    let row = format!("<td><code>{}</code></td>", v.name);
                    let line = html.lines().find(|l| l.starts_with(&format!("<tr>{row}")));
                    let line = line.unwrap_or_else(|| panic!("no row of {}", v.name));
                    assert!(line.contains(&format!("<td>[{lo}, {hi}]</td>")), "{line}");
                    ranged += 1;
                }
            }
            assert!(ranged >= 2, "{}", p.model_identifier);
            assert!(html.contains(&format!("<h1>{}</h1>", md.model_name)));
            assert!(html.contains(&md.guid));
            // the section of docs/parameters.md, with its headings one level up
            assert!(
                html.contains("<h2>Every parameter</h2>"),
                "{}",
                p.model_identifier
            );
            assert!(!html.contains("<h3>Every parameter</h3>"));
            for (path, _) in crate::licenses::OWN {
                assert!(html.contains(&format!("href=\"{path}\"")), "{path}");
            }
            assert!(html.contains("href=\"licenses/license.txt\""));
        }
    }

    #[test]
    fn the_controller_page_has_its_own_section_and_not_the_plants() {
        let md = description(CONTROLLER.xml);
        let html = index_html(&md, &["linux64"]);
        assert!(html.contains("<h2>Index order of A0 and B0</h2>"));
        // the measured α input starts at the trim, shown as the parameter tables show numbers
        let alpha: f64 = md
            .variable("alpha")
            .unwrap()
            .start
            .as_ref()
            .unwrap()
            .parse()
            .unwrap();
        let shown = format!(
            "<td><code>alpha</code></td><td>rad (shown in deg)</td><td>{}</td>",
            readable(alpha)
        );
        assert!(html.contains(&shown), "{shown}");
        assert!(readable(alpha).len() < 12, "six significant digits");
        assert!(!html.contains("<code>C_Pde</code>"), "a plant parameter");
        let html = index_html(&description(PLANT.xml), &["linux64", "win64"]);
        assert!(!html.contains("Index order of A0 and B0"));
        assert!(html.contains("with binaries for <code>linux64</code>, <code>win64</code>."));
    }

    #[test]
    fn pages_are_well_formed_and_escape_the_xml_text() {
        for p in [PLANT, CONTROLLER] {
            assert_well_formed(&index_html(&description(p.xml), &["linux64"]));
        }
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="A&lt;B" guid="g" description="x &amp; y">
  <CoSimulation modelIdentifier="Odd"/>
  <ModelVariables>
    <ScalarVariable name="u&lt;1&gt;" valueReference="1" causality="input" variability="continuous" description="a &quot;b&quot;">
      <Real start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;
        let html = index_html(&description(xml), &["linux64"]);
        assert_well_formed(&html);
        assert!(html.contains("<h1>A&lt;B</h1>"), "{html}");
        assert!(html.contains("<code>u&lt;1&gt;</code>"), "{html}");
        assert!(html.contains("<p>x &amp; y.</p>"), "{html}");
        assert!(html.contains("a &quot;b&quot;"), "{html}");
        // an FMU without a section in docs/parameters.md gets the page without one
        assert!(!html.contains("Every parameter"));
    }

    #[test]
    fn sections_end_at_the_next_fmu() {
        let controller = parameters_section("AdaptivePIF").unwrap();
        assert!(controller.starts_with('\n') || controller.starts_with("###"));
        assert!(!controller.contains("\n## "));
        assert!(controller.contains("<!-- end generated: AdaptivePIF -->"));
        let plant = parameters_section("ElasticGHV").unwrap();
        assert!(plant.contains("<!-- end generated: ElasticGHV -->"));
        assert!(parameters_section("Adaptive").is_none());
    }
}
