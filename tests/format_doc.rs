//! Every example in docs/scene-format.md parses and builds without errors.

mod common;

#[test]
fn every_example_in_the_format_reference_builds() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/scene-format.md");
    let doc = std::fs::read_to_string(path).unwrap();
    let mut examples = Vec::new();
    let mut lines = doc.lines();
    while let Some(line) = lines.next() {
        if line.trim() == "```" {
            let body: Vec<&str> = lines.by_ref().take_while(|l| l.trim() != "```").collect();
            if body.first().is_some_and(|l| l.starts_with("size")) {
                examples.push(body.join("\n"));
            }
        }
    }
    assert!(examples.len() >= 6, "found {} examples", examples.len());
    for (i, text) in examples.iter().enumerate() {
        let (messages, built) = common::diagnostics("doc", text.as_bytes());
        assert!(
            built && !messages.contains(": error: "),
            "example {i} fails:\n{text}\n{messages}"
        );
        glint::render_str(text).unwrap_or_else(|d| panic!("example {i}: {d:?}"));
    }
}
