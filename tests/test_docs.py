"""Every document a tracked file names is in the repository, and every docs/model.md §N exists."""
import json
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MODEL_MD = ROOT / "docs" / "model.md"

# A file name that a document only uses as an example, or that a test creates itself: (name, why).
EXAMPLE_NAMES = {
    "NN_topic.ipynb": "the naming pattern of a new notebook (CONTRIBUTING.md)",
    "my_ship.toml": "the user's own copy of the ship file (README.md)",
    "our_trial_2027.csv": "a record the student will add (notebook m1)",
    "x.csv": "an example argument in a docstring (datafiles.py)",
    "RECORD.csv": "the placeholder of the `evaluate` command's record argument (maneuverlib/cli_records.py, docs, m1)",
    "trial.csv": "an example record name in notebook m1's instructions",
    "big.csv": "the scratch record the records benchmark writes and deletes",
    "06_circle_test.updated-2027-03-01.ipynb": "the example of an update offered beside a copy (README)",
    "NAME.updated-YYYY-MM-DD.ipynb": "the pattern of an offered update (maneuverlib/course/workspace.py)",
    "x.ipynb": "a scratch notebook a test writes into its own git repository",
    "01_a.updated-2027-02-01-2.ipynb": "the name of a second update a workspace test expects",
    "missing.toml": "a ship file the bad-input tests name because it does not exist",
    "class.csv": "the instructor's students file for `python -m maneuverlib course` (docs/instructor.md)",
    "grades.csv": "what `nbgrader export` writes (docs/instructor.md)",
    "your_record.csv": "a student's own record in the hand-out (m1's note, maneuverlib/course/student.py)",
    "nbgrader_config.py": "the config file an instructor's nbgrader course folder holds (README, test_nbgrader)",
}

# A path-like word ending in a document suffix, not part of a longer path, glob or URL.
DOCUMENT = re.compile(r"(?<![\w./*-])((?:\.\./)*(?:[\w.-]+/)*[\w-][\w.-]*\.(?:md|ipynb|toml|csv|py|txt))(?![\w/])")
# "docs/model.md §5", and both ends of "§3-5" or "§2 and 7"
SECTION_REF = re.compile(r"docs/model\.md\s*§\s*(\d+)(?:\s*(?:-|and|,)\s*(\d+))?")
CREATED_BY_TEST = re.compile(r'\w\)?\s*/\s*"([^"]+)"')  # tmp_path / "x.toml", Path(folder) / "x.toml"
# Spelled in two pieces so that this file does not itself name them.
FORBIDDEN = ["MODEL" + ".md", "../" + "shared", "/work/" + "shared"]


def _tracked_files():
    """Return the repository's text files (tracked, or new and not ignored) as {relative path: text}."""
    try:
        listing = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                                 capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: the tracked files are unknown")
    texts = {}
    for name in listing.stdout.splitlines():
        path = ROOT / name
        if not path.is_file():
            continue
        try:
            texts[name] = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
    return texts


TRACKED = _tracked_files() if (ROOT / ".git").exists() else {}


def model_sections():
    """Return the section numbers of docs/model.md (its '## N. Title' headers)."""
    return {int(n) for n in re.findall(r"^## (\d+)\. ", MODEL_MD.read_text(encoding="utf-8"), flags=re.M)}


def dangling_documents(texts):
    """Return [(file, name)] for each document name in texts that is not in the repository."""
    basenames = {Path(name).name for name in [*TRACKED, *texts]}
    missing = []
    for file, text in texts.items():
        created = set(CREATED_BY_TEST.findall(text))
        for match in DOCUMENT.finditer(text):
            ref = match.group(1)
            name = Path(ref).name
            if name in EXAMPLE_NAMES or name in created:
                continue
            if "/" in ref:
                found = (ROOT / ref).exists() or ((ROOT / file).parent / ref).exists()
            else:
                found = name in basenames
            if not found:
                missing.append((file, ref))
    return missing


def dangling_sections(texts, sections):
    """Return [(file, N)] for each 'docs/model.md §N' (or '§N' inside docs/model.md) with no section N."""
    missing = []
    for file, text in texts.items():
        pattern = re.compile(r"§\s*(\d+)()") if file == "docs/model.md" else SECTION_REF
        cited = [int(n) for pair in pattern.findall(text) for n in pair if n]
        missing += [(file, n) for n in cited if n not in sections]
    return missing


def test_model_reference_has_sections_one_to_sixteen_in_order():
    numbers = [int(n) for n in re.findall(r"^## (\d+)\. ", MODEL_MD.read_text(encoding="utf-8"), flags=re.M)]
    assert numbers == list(range(1, 17))


def test_no_tracked_file_names_a_document_that_is_not_in_the_repository():
    assert TRACKED, "no tracked files found"
    assert dangling_documents(TRACKED) == []


def test_every_model_section_reference_points_at_an_existing_section():
    assert dangling_sections(TRACKED, model_sections()) == []


def test_the_course_cites_the_model_reference_from_notebooks_library_tests_and_data():
    citing = {file.split("/")[0] for file, text in TRACKED.items() if SECTION_REF.search(text)}
    assert {"notebooks", "maneuverlib", "tests", "data", "README.md"} <= citing


@pytest.mark.parametrize("word", FORBIDDEN)
def test_no_tracked_file_mentions_material_outside_the_repository(word):
    assert [file for file, text in TRACKED.items() if word in text] == []


def test_the_checks_catch_a_missing_document_and_a_missing_section():
    gone_section, gone_doc, gone_notebook = "docs/model.md §" + "98", "docs/nothere" + ".md", "09_gone" + ".ipynb"
    scratch, module = "notebooks/scratch" + ".ipynb", "maneuverlib/scratch" + ".py"
    texts = {scratch: f"see {gone_section} and {gone_doc} and {gone_notebook}",
             "README.md": "[model](docs/model.md), data/vlcc.toml, 01_free_fall.ipynb, docs/model.md §5",
             module: "docs/model.md §3-" + "99"}
    assert dangling_documents(texts) == [(scratch, gone_doc), (scratch, gone_notebook)]
    assert dangling_sections(texts, model_sections()) == [(scratch, 98), (module, 99)]


def test_markdown_links_in_notebooks_resolve():
    link = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")
    missing = []
    for file, text in TRACKED.items():
        if not file.endswith(".ipynb"):
            continue
        for cell in json.loads(text)["cells"]:
            if cell["cell_type"] != "markdown":
                continue
            for target in link.findall("".join(cell["source"])):
                if "://" in target:
                    continue
                if not ((ROOT / file).parent / target).exists():
                    missing.append((file, target))
    assert missing == []


COURSE = sorted((ROOT / "notebooks").glob("0[0-7]_*.ipynb"))


def _markdown(path):
    return ["".join(c["source"]) for c in json.loads(path.read_text(encoding="utf-8"))["cells"]
            if c["cell_type"] == "markdown"]


@pytest.mark.parametrize("path", COURSE, ids=lambda p: p.name)
def test_course_notebook_headers_are_numbered_one_two_three(path):
    headers = [line for text in _markdown(path) for line in text.splitlines() if line.startswith("## ")]
    numbers = [int(m.group(1)) if (m := re.match(r"## (\d+)\. \S", h)) else None for h in headers]
    assert numbers == list(range(1, len(headers) + 1)), headers


@pytest.mark.parametrize("path", COURSE, ids=lambda p: p.name)
def test_course_notebook_links_the_map_and_ends_with_references(path):
    cells = _markdown(path)
    assert cells[0].startswith("# ")
    if path.stem != "00_course":
        assert "[Course map](00_course.ipynb)" in cells[0] and "[Course map](00_course.ipynb)" in cells[-1]
    last = cells[-1]
    assert re.match(r"## \d+\. References", last)
    for source in ["Guide for Vessel Maneuverability", "MSC.137(76)", "MSC/Circ.1053", "Nomoto", "Kuttenkeuler"]:
        assert source in last, f"{path.name}: References lack {source}"


def test_course_map_and_readme_list_every_notebook():
    course_map = "\n".join(_markdown(ROOT / "notebooks" / "00_course.ipynb"))
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        assert path.stem == "00_course" or f"({path.name})" in course_map, f"00_course does not link {path.name}"
        assert f"`{path.stem}`" in readme, f"README's table lacks {path.stem}"


def test_no_figure_text_smaller_than_nine_points_in_notebooks_and_plots():
    small = re.compile(r"fontsize=[0-8]\b|fontsize=\\?[\"'](?:small|x-small|xx-small)")
    files = [*sorted((ROOT / "notebooks").glob("*.ipynb")), ROOT / "maneuverlib" / "plots.py"]
    assert [p.name for p in files if small.search(p.read_text(encoding="utf-8"))] == []
