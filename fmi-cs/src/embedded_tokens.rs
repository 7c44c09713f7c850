//! The text of `FMI_CS_EMBEDDED_TOKENS` (`identifier guid token`, one model per line), read
//! by the build script into a compiled table ([`crate::abi`]'s `EMBEDDED_TOKENS`). Shared by
//! the build script (`#[path]`) and the library, so that the library's unit tests test the
//! parser the build runs.

/// The `(identifier, guid, token)` of each line; an error names a line that is not three
/// fields, so that a malformed variable fails the build instead of shipping a model that
/// refuses every GUID.
pub fn parse_token_lines(text: &str) -> Result<Vec<(&str, &str, &str)>, String> {
    text.lines()
        .filter(|line| !line.trim().is_empty())
        .map(|line| {
            let fields: Vec<&str> = line.split_whitespace().collect();
            match fields[..] {
                [identifier, guid, token] => Ok((identifier, guid, token)),
                _ => Err(format!(
                    "FMI_CS_EMBEDDED_TOKENS: '{line}' is not 'identifier guid token'"
                )),
            }
        })
        .collect()
}
