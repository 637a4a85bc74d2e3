//! One self-contained HTML page from a Markdown report: tables rendered (CommonMark with
//! tables, by pulldown-cmark), every SVG image put inline so that the markers' tooltips show
//! on hover, a small stylesheet, no script and nothing fetched from a network.

use pulldown_cmark::{html, CowStr, Event, Options, Parser, Tag, TagEnd};

/// The stylesheet of the page.
const STYLE: &str = "body{font-family:sans-serif;max-width:1700px;margin:2em auto;padding:0 1em;\
line-height:1.4;color:#222}table{border-collapse:collapse;margin:1em 0;font-size:0.9em}\
th,td{border:1px solid #ccc;padding:0.2em 0.5em;text-align:left}th{background:#f3f3f3}\
code{background:#f6f6f6;padding:0 0.2em}.figure svg{max-width:100%;height:auto;\
border:1px solid #eee}";

/// `text` with the HTML special characters escaped.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The HTML page of `markdown` titled `title`. An image whose target `svg` returns a
/// document for is replaced by that SVG inline (its XML declaration dropped), in a
/// `<span class="figure" id="<target>">`; any other image stays an `<img>`.
pub fn html_page(title: &str, markdown: &str, svg: &dyn Fn(&str) -> Option<String>) -> String {
    let mut events = Vec::new();
    let mut skipping = false;
    for event in Parser::new_ext(markdown, Options::ENABLE_TABLES) {
        match event {
            Event::Start(Tag::Image { ref dest_url, .. }) => match svg(dest_url) {
                Some(doc) => {
                    let body = match doc.find("<svg") {
                        Some(at) => &doc[at..],
                        None => doc.as_str(),
                    };
                    events.push(Event::Html(CowStr::from(format!(
                        "<span class=\"figure\" id=\"{}\">{body}</span>",
                        escape(dest_url)
                    ))));
                    skipping = true;
                }
                None => events.push(event),
            },
            Event::End(TagEnd::Image) if skipping => skipping = false,
            _ if skipping => {}
            other => events.push(other),
        }
    }
    let mut body = String::new();
    html::push_html(&mut body, events.into_iter());
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n",
        escape(title)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_render_and_svg_images_go_inline() {
        let md = "# Report\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n![fig](fig.svg)\n\n\
                  ![photo](photo.png)\n\n[data](curve1.json)\n";
        let page = html_page("R & D", md, &|name| {
            (name == "fig.svg")
                .then(|| "<?xml version=\"1.0\"?>\n<svg><title>LP1</title></svg>".into())
        });
        assert!(page.starts_with("<!DOCTYPE html>"));
        assert!(page.contains("<title>R &amp; D</title>"));
        assert!(page.contains("<table>") && page.contains("<td>2</td>"));
        assert!(page.contains(
            "<span class=\"figure\" id=\"fig.svg\"><svg><title>LP1</title></svg></span>"
        ));
        assert!(!page.contains("<?xml"));
        // The alt text of the inlined image is not left over.
        assert!(!page.contains(">fig<"));
        assert!(page.contains("<img src=\"photo.png\" alt=\"photo\""));
        assert!(page.contains("<a href=\"curve1.json\">data</a>"));
        assert!(!page.contains("<script"));
    }
}
