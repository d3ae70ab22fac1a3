"""The licence files and CITATION.cff agree with what the packages declare.

- `Cargo.toml` (`[workspace.package] license`, which every crate inherits),
  `fem_reference/pyproject.toml` and `python/skelbench_report/pyproject.toml` declare
  `MIT OR Apache-2.0`; for each licence of the expression its file exists: `LICENSE-MIT` is the
  MIT licence (the SPDX text) with the copyright line of the skelbench authors, `LICENSE-APACHE`
  the Apache License 2.0 as published (its SHA-256, and byte for byte the Debian copy in
  /usr/share/common-licenses where that exists).
- `CITATION.cff` parses as YAML, has the keys schema 1.2.0 requires, the version of
  `Cargo.toml` and of both pyproject files, the same licences, and a reference to the paper
  the project implements with the title and authors `METHOD.md` gives.
"""

from __future__ import annotations

import hashlib
import re
import tomllib
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
DECLARED = "MIT OR Apache-2.0"
FILES = {"MIT": "LICENSE-MIT", "Apache-2.0": "LICENSE-APACHE"}
PYPROJECTS = ["fem_reference/pyproject.toml", "python/skelbench_report/pyproject.toml"]

# The MIT licence's text (SPDX `MIT`) after its copyright line, compared word by word.
MIT_BODY = """Permission is hereby granted, free of charge, to any person obtaining a copy of this software
and associated documentation files (the "Software"), to deal in the Software without restriction,
including without limitation the rights to use, copy, modify, merge, publish, distribute,
sublicense, and/or sell copies of the Software, and to permit persons to whom the Software is
furnished to do so, subject to the following conditions:
The above copyright notice and this permission notice shall be included in all copies or
substantial portions of the Software.
THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND, EXPRESS OR IMPLIED, INCLUDING BUT
NOT LIMITED TO THE WARRANTIES OF MERCHANTABILITY, FITNESS FOR A PARTICULAR PURPOSE AND
NONINFRINGEMENT. IN NO EVENT SHALL THE AUTHORS OR COPYRIGHT HOLDERS BE LIABLE FOR ANY CLAIM,
DAMAGES OR OTHER LIABILITY, WHETHER IN AN ACTION OF CONTRACT, TORT OR OTHERWISE, ARISING FROM, OUT
OF OR IN CONNECTION WITH THE SOFTWARE OR THE USE OR OTHER DEALINGS IN THE SOFTWARE."""
# SHA-256 of the Apache License 2.0 as published (LICENSE-2.0.txt of the Apache Software
# Foundation, the text Debian ships as /usr/share/common-licenses/Apache-2.0).
APACHE_SHA256 = "cfc7749b96f63bd31c3c42b5c471bf756814053e847c10f3eb003417bc523d30"
DEBIAN_APACHE = Path("/usr/share/common-licenses/Apache-2.0")
# The keys CITATION.cff schema 1.2.0 requires of the file and of each reference.
CFF_REQUIRED = ["cff-version", "message", "title", "authors"]
CFF_REFERENCE_REQUIRED = ["type", "title", "authors"]


def cargo_package() -> dict:
    return tomllib.loads((REPO / "Cargo.toml").read_text())["workspace"]["package"]


def pyproject(path: str) -> dict:
    return tomllib.loads((REPO / path).read_text())["project"]


def cff() -> dict:
    return yaml.safe_load((REPO / "CITATION.cff").read_text(encoding="utf-8"))


def test_every_package_declares_the_same_licences():
    assert cargo_package()["license"] == DECLARED
    for crate in sorted((REPO / "crates").glob("*/Cargo.toml")):
        package = tomllib.loads(crate.read_text())["package"]
        assert package.get("license") == {"workspace": True}, f"{crate}: license not inherited from the workspace"
    for path in PYPROJECTS:
        assert pyproject(path)["license"] == DECLARED, path


def test_a_file_for_each_declared_licence():
    ids = DECLARED.split(" OR ")
    assert sorted(ids) == sorted(FILES)
    for spdx in ids:
        assert (REPO / FILES[spdx]).is_file(), f"{FILES[spdx]} missing for the declared {spdx}"


def test_mit_text():
    lines = (REPO / "LICENSE-MIT").read_text().splitlines()
    assert lines[0] == "MIT License"
    assert lines[2] == "Copyright (c) the skelbench authors"
    assert " ".join("\n".join(lines[3:]).split()) == " ".join(MIT_BODY.split())


def test_apache_text():
    data = (REPO / "LICENSE-APACHE").read_bytes()
    print(f"\nLICENSE-APACHE sha256 {hashlib.sha256(data).hexdigest()}")
    assert hashlib.sha256(data).hexdigest() == APACHE_SHA256
    assert b"Apache License\n                           Version 2.0, January 2004" in data
    if DEBIAN_APACHE.is_file():
        assert data == DEBIAN_APACHE.read_bytes()


def test_citation_parses_with_required_keys():
    c = cff()
    for key in CFF_REQUIRED:
        assert c.get(key), f"CITATION.cff: no {key}"
    assert c["cff-version"] == "1.2.0" and c.get("type") == "software"
    assert all(isinstance(a, dict) and (a.get("name") or a.get("family-names")) for a in c["authors"])
    for i, ref in enumerate(c.get("references", [])):
        for key in CFF_REFERENCE_REQUIRED:
            assert ref.get(key), f"CITATION.cff: references[{i}] has no {key}"


def test_citation_version_and_licence_match_the_packages():
    c = cff()
    version = cargo_package()["version"]
    print(f"\nCargo.toml {version}, CITATION.cff {c['version']}, " + ", ".join(f"{p} {pyproject(p)['version']}" for p in PYPROJECTS))
    assert str(c["version"]) == version
    for path in PYPROJECTS:
        assert pyproject(path)["version"] == version, path
    assert sorted(c["license"]) == sorted(DECLARED.split(" OR "))


def test_citation_references_the_paper_of_method_md():
    method = (REPO / "METHOD.md").read_text(encoding="utf-8")
    source = re.search(r'Source: (.*?), "(.*?)"\s*\(.*?(\d{4})', method, re.S)
    authors = [a.strip() for a in re.split(r",", source.group(1).replace("\n", " "))]
    title = " ".join(source.group(2).split())
    year = int(source.group(3))
    papers = [r for r in cff().get("references", []) if r.get("title") == title]
    assert papers, f"CITATION.cff: no reference titled {title!r} (METHOD.md's source)"
    paper = papers[0]
    assert paper["year"] == year
    # METHOD.md writes "T. Cui": initial of the given name, then the family name.
    cited = [f"{a['given-names'][0]}. {a['family-names']}" for a in paper["authors"]]
    assert cited == authors, f"CITATION.cff authors {cited}, METHOD.md {authors}"


@pytest.mark.parametrize("path", ["LICENSE-MIT", "LICENSE-APACHE", "CITATION.cff"])
def test_licence_files_are_plain_utf8_text(path):
    text = (REPO / path).read_bytes().decode("utf-8")
    assert text.endswith("\n") and "\r" not in text
