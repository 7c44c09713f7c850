"""What a user reads: descriptions, documentation and READMEs cite the publications
(by the keys of the README's References), never the internal names of our copies of them."""

import html
import re
import zipfile

import pytest

from conftest import ROOT, all_fmus

FMUS = all_fmus()
FILE_KEY = re.compile(r"\bseeds?[ _-]?00[0-4]|\bseed `00[0-4]|\bseed00[0-4]", re.I)
KEY = re.compile(r"\[([A-Z][^\[\]`]*?)\]")


def references():
    """Keys of the README's References section."""
    text = (ROOT / "README.md").read_text()
    section = text.split("## References", 1)[1].split("\n## ", 1)[0]
    return set(re.findall(r"^- \[([^\]]+)\]", section, re.M))


def product_texts():
    """Every text file of the product, and every text member of the shipped archives."""
    patterns = ["README.md", "*/README.md", "cosim/src/cosim/**/*.py", "cosim/src/cosim/**/*.md", "cosim/studies/*.toml", "cosim/benchmarks/*.py",
                "fmu-*/src/**/*.rs", "fmu-*/examples/*.rs", "fmu-*/tests/*.rs", "fmi-cs/src/*.rs", "packaging/*.md",
                "modelDescription/src/*.rs", "packaging/src/*.rs", "scripts/*.sh", "tests/*.py",
                "dist/*.md", "dist/*.ssp", "dist/3.0/*.ssp"]
    for pattern in patterns:
        for path in sorted(ROOT.glob(pattern)):
            if path.suffix == ".ssp":
                with zipfile.ZipFile(path) as z:
                    yield path, html.unescape("\n".join(z.read(n).decode() for n in z.namelist() if n.endswith((".ssd", ".xml"))))
            elif path.name != "test_citations.py":
                yield path, path.read_text()
    for fmu in FMUS:
        with zipfile.ZipFile(fmu) as z:
            for name in ("modelDescription.xml", "documentation/index.html"):
                yield fmu / name, html.unescape(z.read(name).decode())


def test_no_internal_file_names_in_the_product(dist):
    found = []
    for path, text in product_texts():
        for lineno, line in enumerate(text.splitlines(), 1):
            if FILE_KEY.search(line):
                found.append(f"{path.relative_to(ROOT)}:{lineno}: {line.strip()[:120]}")
    assert not found, "cite the publication by its key instead:\n" + "\n".join(found)


def test_every_cited_key_is_in_the_references(dist):
    known = references()
    assert {"Riazian & Zarkandy", "Guglielmino 2008", "Full vehicle", "Zamahsari 2010", "Ceiling algorithm"} <= known
    unknown = []
    for path, text in product_texts():
        if path.suffix in (".rs", ".xml"):
            continue  # Rust's [`links`] and XML are no citations; notes are checked in the HTML
        for key in KEY.findall(text):
            if any(word in key for word in (" 20", "&", "algorithm", "vehicle")) and key not in known:
                unknown.append(f"{path.relative_to(ROOT)}: [{key}]")
    assert not unknown, "\n".join(unknown)


@pytest.mark.parametrize("fmu", FMUS, ids=[f.stem for f in FMUS])
def test_documentation_says_where_the_defaults_come_from(fmu):
    with zipfile.ZipFile(fmu) as z:
        page = html.unescape(z.read("documentation/index.html").decode())
    assert "<h2>Defaults and sources</h2>" in page
    notes = page.split("<h2>Defaults and sources</h2>", 1)[1]
    cited = set(KEY.findall(notes.split("<h2>References</h2>")[0]))
    listed = set(re.findall(r"<li>\[([^\]]+)\]", notes))
    assert cited & references() == listed, "each cited key, and only those, is listed in full"
