"""The README opens with the result: under 250 lines, and its first 40 lines hold the verdict of
the committed report, an image of that report and the two commands.

- The verdict's counts (how many of the suite's scenes each use's cheapest configuration meets)
  and the frame-skeleton's ranges are recomputed from `reports/default-suite/verdict.csv` and
  `summary.csv`, so that the sentence cannot drift from the report it quotes.
- The image link names an existing PNG file; the two commands are the lines of the "Two
  commands" block, and the test command is the one `.ci/run` calls.
- Every relative link of the README and of `docs/*.md` names an existing file (and, with an
  anchor, a heading of it), which `tests/test_doc_paths.py` leaves out for `../` links.
- The README's BibTeX block agrees with `CITATION.cff` (version, release date, the paper's title
  and year).
"""

from __future__ import annotations

import csv
import re
from collections import Counter
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
REPORT = REPO / "reports" / "default-suite"
MAX_LINES = 250
HEAD_LINES = 40
MAIN_JOB = "cargo run --release -p skelbench -- run"
TEST_COMMAND = "bash scripts/test.sh"
LINK = re.compile(r"(!?)\[[^\]]*\]\(([^)\s]+)\)")


def head() -> str:
    """The README's first HEAD_LINES lines with every run of whitespace made one space."""
    lines = README.read_text(encoding="utf-8").splitlines()[:HEAD_LINES]
    return " ".join(" ".join(lines).split())


def rows(name: str) -> list[dict]:
    with (REPORT / name).open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def stated_range(text: str, label: str) -> list[tuple[float, float]]:
    """The two ends of the range `A-B %` that follows `label` in `text`, each with half a unit of
    its own last digit (the rounding it was written with)."""
    m = re.search(re.escape(label) + r" (\d+(?:\.\d+)?)-(\d+(?:\.\d+)?) %", text)
    assert m, f"README: no '{label} A-B %' in the first {HEAD_LINES} lines"
    return [(float(g), 0.5 * 10.0 ** -(len(g.split(".")[1]) if "." in g else 0)) for g in m.groups()]


def test_readme_is_short():
    n = len(README.read_text(encoding="utf-8").splitlines())
    print(f"\nREADME.md: {n} lines (bound: under {MAX_LINES})")
    assert n < MAX_LINES


def test_the_verdict_opens_the_readme_and_matches_the_report():
    text = head()
    verdict = rows("verdict.csv")
    scenes = sorted({r["scene"] for r in verdict})
    total = len(scenes)
    assert f"{total} scenes" in text, f"README: the verdict does not say the suite has {total} scenes"
    assert "bash scripts/verdict_table.sh" in text, "README: no command that regenerates the verdicts"
    for use in ("eye", "both"):
        chosen = Counter(r["cheapest"] for r in verdict if r["use"] == use)
        config, n = chosen.most_common(1)[0]
        print(f"{use}: {config} chosen on {n} of {total} scenes")
        assert f"`{config}`" in text and (f"for the {use}" if use == "eye" else "for both") in text
        assert f"on {n} of {total}" in text, f"README: the {use} verdict should say 'on {n} of {total}'"
    hand = Counter(r["cheapest"] for r in verdict if r["use"] == "hand")
    print(f"hand: {dict(hand)}")
    for config in ("halfspace/hertz", "frame/contact"):
        assert f"`{config}` on {hand[config]}" in text, f"README: the hand verdict should give `{config}` on {hand[config]}"
    peer = sum(n for c, n in hand.items() if c.startswith("subtract/"))
    assert f"the subtraction peer on the other {peer}" in text
    assert sum(hand.values()) == total and "" not in hand


def test_the_frame_skeleton_figures_are_the_reports():
    text = head()
    verdict = rows("verdict.csv")
    assert all(r["cheapest"] != "frame/corrected" for r in verdict)
    assert "`frame/corrected`) meets no use on any scene" in text
    summary = [r for r in rows("summary.csv") if r["method"] == "frame/corrected"]
    assert len(summary) == len({r["scene"] for r in verdict})
    # "meets no use": on every scene its worst step misses the force target (the hand, both) and
    # the field target (the eye, both) of the report's verdicts.
    force_target = float(next(r["force_target"] for r in verdict if r["use"] == "hand"))
    field_target = float(next(r["field_target"] for r in verdict if r["use"] == "eye"))
    worst_force = min(float(r["force_error_worst"]) for r in summary)
    worst_field = min(float(r["rel_l2_worst"]) for r in summary)
    print(f"frame/corrected: smallest worst force error {100 * worst_force:.3g} % (target {100 * force_target:.3g} %), "
          f"smallest worst relative L2 {100 * worst_field:.3g} % (target {100 * field_target:.3g} %)")
    assert worst_force > force_target and worst_field > field_target
    for label, column in (("relative L2 field error is", "rel_l2_mean"), ("force error", "force_error_mean")):
        (lo, lo_half), (hi, hi_half) = stated_range(text, label)
        values = [100 * float(r[column]) for r in summary]
        print(f"frame/corrected {column}: README {lo:g}-{hi:g} %, report {min(values):.4g}-{max(values):.4g} % "
              f"(bound: the README's rounding, {lo_half:g} and {hi_half:g})")
        assert abs(lo - min(values)) <= lo_half and abs(hi - max(values)) <= hi_half


def test_an_image_of_the_report_in_the_first_lines():
    images = [target for bang, target in LINK.findall(head()) if bang]
    assert images, f"README: no image in the first {HEAD_LINES} lines"
    for target in images:
        path = REPO / target
        print(f"image: {target}")
        assert path.is_file(), f"README: the image {target} does not exist"
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{target} is not a PNG file"


def test_the_two_commands_in_the_first_lines():
    lines = README.read_text(encoding="utf-8").splitlines()[:HEAD_LINES]
    assert "## Two commands" in lines
    start = lines.index("## Two commands")
    fence = next(i for i in range(start, len(lines)) if lines[i].startswith("```"))
    end = next(i for i in range(fence + 1, len(lines)) if lines[i] == "```")
    block = lines[fence + 1 : end]
    print(f"Two commands: lines {fence + 2}-{end} of the README")
    assert MAIN_JOB in block and TEST_COMMAND in block
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert TEST_COMMAND in ci, ".ci/run does not call the README's test command"


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation but `-` and `_` dropped, spaces `-`."""
    text = re.sub(r"[`*]", "", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def test_every_relative_link_of_the_readme_and_docs_exists():
    docs = [README, *sorted((REPO / "docs").glob("*.md"))]
    assert len(docs) > 1, "no docs/*.md"
    checked, errors = 0, []
    for doc in docs:
        for n, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), 1):
            for _, target in LINK.findall(line):
                if "://" in target or target.startswith("mailto:"):
                    continue
                path, _, anchor = target.partition("#")
                file = (doc.parent / path).resolve() if path else doc
                checked += 1
                if not file.exists():
                    errors.append(f"{doc.relative_to(REPO)}:{n}: {target}: no such file")
                elif anchor:
                    heads = [_slug(h) for h in re.findall(r"^#+ (.*)$", file.read_text(encoding="utf-8"), re.M)]
                    if anchor not in heads:
                        errors.append(f"{doc.relative_to(REPO)}:{n}: {target}: no heading with that anchor")
    print(f"{len(docs)} documents, {checked} relative links, {len(errors)} broken")
    assert not errors, "\n".join(errors)


def test_the_bibtex_block_agrees_with_citation_cff():
    text = README.read_text(encoding="utf-8")
    m = re.search(r"```bibtex\n(.*?)```", text, re.S)
    assert m, "README: no ```bibtex block"
    bib = " ".join(m.group(1).split())
    cff = yaml.safe_load((REPO / "CITATION.cff").read_text(encoding="utf-8"))
    assert "@software{" in bib
    assert f"version = {{{cff['version']}}}" in bib
    assert f"date = {{{cff['date-released']}}}" in bib
    assert f"year = {{{cff['date-released'][:4]}}}" in bib
    paper = cff["references"][0]
    assert f"title = {{{paper['title']}}}" in bib and f"year = {{{paper['year']}}}" in bib
    authors = " and ".join(f"{a['family-names']}, {a['given-names']}" for a in paper["authors"])
    assert f"author = {{{authors}}}" in bib
    chinese = re.search(r"Chinese title: (\S+)", paper["notes"]).group(1)
    assert chinese in bib, "README: the paper's Chinese title is not in its BibTeX entry"
