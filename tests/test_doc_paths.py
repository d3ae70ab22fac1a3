"""Every path a Markdown file of the repository names exists, and every source file of a crate is
named in that crate's ARCHITECTURE.md.

A "path" is a backticked token or a link target of the form `dir/.../name` whose first component
is a file or folder next to the document, in the repository's root, or in the document's crate
(so `src/lib.rs` in a crate's README is that crate's); a bare file name with a source extension
(`budget.rs`, `pipeline.py`) must be a file the repository tracks. Tokens with wildcards, brace or
angle placeholders, `...`, URLs and output paths of a run (under a report or run folder the
document describes, listed in OUTPUT_DIRS) are not paths of the repository and are skipped.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

# Folders a document describes as a run's output, not as part of the repository: a report folder
# (`vertices/SCENE/...`, `charts/...`, `tables/...`), a reference run's output and its cache.
OUTPUT_DIRS = {"vertices", "charts", "tables", "cache", "out", "tmp", "runs", "trend", "COMPLETE"}

# Extensions of the source files whose bare names must exist somewhere in the repository.
SOURCE_EXT = (".rs", ".py")

TOKEN = re.compile(r"`([^`\s]+)`|\]\(([^)\s#]+)(?:#[^)]*)?\)")
PATHLIKE = re.compile(r"^[A-Za-z0-9_.\-/]+$")


def tracked() -> list[Path]:
    out = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout
    return [REPO / line for line in out.splitlines() if line]


def documents() -> list[Path]:
    """The repository's own Markdown files (not those inside committed reports or fixtures, which
    a run or a generator writes)."""
    return [p for p in tracked() if p.suffix == ".md" and not _generated(p) and p.exists()]


def _generated(p: Path) -> bool:
    rel = p.relative_to(REPO).parts
    return "fixtures" in rel or (rel[0] in ("reports", "sweeps") and p.name != "README.md") or rel[0] in ("target", ".venv")


def crate_of(doc: Path) -> Path | None:
    rel = doc.relative_to(REPO).parts
    return REPO / rel[0] / rel[1] if len(rel) >= 3 and rel[0] == "crates" else None


def candidates(doc: Path) -> list[tuple[int, str]]:
    """(line number, token) of every path-like token of `doc`, code blocks included."""
    found = []
    for n, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), 1):
        for m in TOKEN.finditer(line):
            tok = (m.group(1) or m.group(2)).strip().rstrip(".,;:")
            tok = re.sub(r":\d+(-\d+)?$", "", tok)  # file.rs:120 or file.rs:10-20
            if not tok or "://" in tok or tok.startswith(("mailto:", "-", "/")) or not PATHLIKE.match(tok):
                continue
            if "..." in tok or tok.startswith("./") is False and tok.startswith("."):
                continue
            found.append((n, tok))
    return found


def bases(doc: Path) -> list[Path]:
    crate = crate_of(doc)
    out = [doc.parent, REPO]
    if crate is not None:
        out.insert(1, crate)
    return out


# A component in capitals (`NAME`, `SCENE`, `run-TIMESTAMP`, `subtract-TABLES.bin`) stands for any
# name; real names in capitals (`README.md`, `COMPLETE`) are taken literally first.
PLACEHOLDER = re.compile(r"[A-Z][A-Z_]{2,}")


def exists(base: Path, parts: list[str]) -> bool:
    """Whether `parts` under `base` exists, a component in capitals matching any name; a path that
    names a run's output under a placeholder (`reports/run-TIMESTAMP/`) needs only its literal
    prefix, up to the first placeholder, to exist."""
    here = [base]
    for k, part in enumerate(parts):
        nxt = [h / part for h in here if (h / part).exists()]
        if not nxt and PLACEHOLDER.search(part):
            pattern = re.compile("^" + PLACEHOLDER.sub(".+", re.escape(part).replace("\\-", "-")) + "$")
            nxt = [c for h in here if h.is_dir() for c in h.iterdir() if pattern.match(c.name)]
            if not nxt:
                return k > 0  # an output that a run makes, below a folder that exists
        if not nxt:
            return False
        here = nxt
    return True


def ignored(token: str) -> bool:
    """Whether git ignores the path `token` (relative to the repository; a trailing `/` names a
    folder, which git's folder patterns need): a run's output folder (`reports/nightly/...`,
    `meshes/NAME/cache/`), which a document may name though a fresh checkout holds none."""
    return subprocess.run(["git", "check-ignore", "-q", "--no-index", token], cwd=REPO).returncode == 0


def broken(doc: Path, names: set[str]) -> list[str]:
    errors = []
    for n, tok in candidates(doc):
        parts = [p for p in tok.split("/") if p not in ("", ".")]
        if not parts:
            continue
        if len(parts) == 1:
            if tok.endswith(SOURCE_EXT) and parts[0] not in names:
                errors.append(f"{doc.relative_to(REPO)}:{n}: `{tok}`: no tracked file has this name")
            continue
        if parts[0] in OUTPUT_DIRS or parts[0] == "..":
            continue
        roots = [b for b in bases(doc) if (b / parts[0]).exists()]
        if not roots:
            continue  # not a path of this repository (a crate name, a unit, a report's file)
        if not any(exists(b, parts) for b in roots) and not ignored(tok):
            errors.append(f"{doc.relative_to(REPO)}:{n}: `{tok}` does not exist (looked under {', '.join(str(b.relative_to(REPO)) or '.' for b in roots)})")
    return errors


def test_every_path_a_document_names_exists():
    docs = documents()
    assert len(docs) >= 20, f"only {len(docs)} Markdown files found: is this the repository root?"
    names = {p.name for p in tracked()}
    errors = [e for d in docs for e in broken(d, names)]
    checked = sum(len(candidates(d)) for d in docs)
    print(f"{len(docs)} documents, {checked} path-like tokens, {len(errors)} broken")
    assert not errors, "paths named in the documentation that do not exist:\n" + "\n".join(errors)


@pytest.mark.parametrize("architecture", sorted((REPO / "crates").glob("*/ARCHITECTURE.md")), ids=lambda p: p.parent.name)
def test_architecture_names_every_source_file(architecture: Path):
    """A crate's ARCHITECTURE.md names each file of its `src/` (by its path under `src/` or its
    bare name), so that the map of the crate has no blank."""
    text = architecture.read_text(encoding="utf-8")
    src = architecture.parent / "src"
    missing = []
    for f in sorted(src.rglob("*.rs")):
        rel = f.relative_to(src).as_posix()
        if f.name in ("lib.rs", "main.rs", "mod.rs"):
            continue  # the crate's or module's root: the map's subject, not one of its rooms
        if rel not in text and f.name not in text:
            missing.append(rel)
    assert not missing, f"{architecture.relative_to(REPO)} does not name: {', '.join(missing)}"


def test_the_checker_catches_a_missing_path(tmp_path):
    """The checker is not vacuous: a document naming a file that is not there is reported, one
    naming files that are there is not."""
    doc = REPO / "crates" / "frame" / "README.md"
    names = {p.name for p in tracked()}
    fake = tmp_path / "x.md"
    fake.write_text("see `crates/frame/src/contact_field.rs` and `not_a_file_anywhere.rs`\n", encoding="utf-8")
    # `broken` reports relative to the repository, so place the fake document inside it.
    inside = doc.parent / "__doc_path_check__.md"
    inside.write_text(fake.read_text(encoding="utf-8"), encoding="utf-8")
    try:
        errors = broken(inside, names)
    finally:
        inside.unlink()
    assert len(errors) == 2, errors
    good = doc.parent / "__doc_path_check_good__.md"
    good.write_text("see `crates/frame/src/lib.rs`, `src/lib.rs` and `budget.rs`\n", encoding="utf-8")
    try:
        assert broken(good, names) == []
    finally:
        good.unlink()
