"""The repository stands on its own: no tracked file points outside it, and MODEL.md has what is cited."""

import re
import subprocess

from conftest import ROOT

OUTSIDE = ".." + "/shared"  # spelled in two pieces so that this file does not match itself


def _tracked_files():
    try:
        listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
        return [ROOT / name for name in listed.decode().split("\0") if name]
    except (OSError, subprocess.CalledProcessError):  # not a git checkout (an unpacked archive, say)
        return [p for p in ROOT.rglob("*") if p.is_file() and not {".git", ".venv", "reports"} & set(p.parts)]


def test_no_tracked_file_refers_outside_the_repository():
    offenders = []
    for path in _tracked_files():
        if path.is_file() and OUTSIDE.encode() in path.read_bytes():
            offenders.append(str(path.relative_to(ROOT)))
    assert not offenders, f"these files refer to {OUTSIDE}: {offenders}"


def test_model_md_holds_the_sections_the_code_cites():
    text = (ROOT / "MODEL.md").read_text()
    headings = [h.lower() for h in re.findall(r"^## (.+)$", text, flags=re.M)]
    for cited in ("default parameters", "support phase", "flight phase", "the stepping rule",
                  "what every simulated jump must satisfy", "coordinates and their order"):
        assert any(h.startswith(cited) for h in headings), cited
    for misprint in ("(8)", "(4)-(5) in flight", "(11)", "(12), its text", "(16)", "(21)"):
        assert f"| {misprint} |" in text, misprint
    assert "docs/schematic.png" in text and (ROOT / "docs" / "schematic.png").exists()


def test_readme_embeds_the_schematic_and_points_to_model_md():
    readme = (ROOT / "README.md").read_text()
    assert "](docs/schematic.png)" in readme and "](MODEL.md)" in readme


#: A Markdown link or image target: ](target) or ](target "title").
LINK = re.compile(r"\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def _anchors(path):
    """GitHub's heading anchors of a Markdown file: lower case, punctuation dropped, spaces to hyphens."""
    return {re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-")
            for h in re.findall(r"^#+ (.+)$", path.read_text(), flags=re.M)}


def test_the_readme_is_a_guide_and_every_link_resolves():
    """The README stays a guide (at most 150 lines, the detail in docs/); every relative link of the README
    and of docs/*.md names a file of the repository, and an anchor one of its headings."""
    readme = ROOT / "README.md"
    assert len(readme.read_text().splitlines()) <= 150
    broken = []
    for page in [readme, *sorted((ROOT / "docs").glob("*.md"))]:
        for target in LINK.findall(page.read_text()):
            if re.match(r"[a-z]+:", target):  # http:, mailto:: not followed offline
                continue
            file, _, anchor = target.partition("#")
            path = (page.parent / file).resolve() if file else page
            if not path.exists() or (anchor and path.suffix == ".md" and anchor not in _anchors(path)):
                broken.append(f"{page.relative_to(ROOT)}: {target}")
    assert not broken, broken


def test_no_log_file_is_tracked():
    """MuJoCo's MUJOCO_LOG.TXT was once committed; logs a run leaves are ignored, never tracked."""
    assert not [p for p in _tracked_files() if p.suffix.lower() in (".txt", ".log") and p.parent == ROOT
                and p.name != "environment.txt"]
