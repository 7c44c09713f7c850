//! Compiles `FMI_CS_EMBEDDED_TOKENS` (set by packaging for the shipped build) into a table
//! of string literals. Why a table and not the text parsed at run time: the first
//! `fmi2Instantiate` after a load then compares a few literals, instead of running a
//! parser, a once-cell and their std helpers whose code is paged in for that one call
//! (each first touch of a code page is a page fault, 4–6 µs on a VM).

#[path = "src/embedded_tokens.rs"]
mod embedded_tokens;

fn main() {
    println!("cargo:rerun-if-env-changed=FMI_CS_EMBEDDED_TOKENS");
    let table = match std::env::var("FMI_CS_EMBEDDED_TOKENS") {
        Ok(text) => {
            let rows = embedded_tokens::parse_token_lines(&text).unwrap_or_else(|e| panic!("{e}"));
            let rows: String = rows
                .iter()
                .map(|(identifier, guid, token)| {
                    format!("    ({identifier:?}, {guid:?}, {token:?}),\n")
                })
                .collect();
            format!("Some(&[\n{rows}])")
        }
        Err(_) => "None".to_string(),
    };
    let out = std::path::Path::new(&std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"))
        .join("embedded_tokens.rs");
    std::fs::write(
        out,
        format!("const EMBEDDED_TOKENS: Option<&[(&str, &str, &str)]> = {table};\n"),
    )
    .expect("OUT_DIR is writable");
}
