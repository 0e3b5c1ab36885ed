"""Every number a lesson's prose states is one the notebook takes as input or prints.

What is checked. The markdown of each lesson (01-08, m1-m3; the course map 00 only gives study
times, which nothing computes) is read without its inline code spans (`...`: code, not claims), its
links' targets and its references section. A number in it is a *claim* when it has three or more
significant figures (148, 0.0104, 29.74; trailing zeros of an integer do not count: 5100 has two),
or carries a unit (15 kn, 2.5 L, 83 %, 0.43 s, 35°), or is written as a power of ten (10^-6, 3e4).
Numbers glued to a letter, a dot or § (A3.59, MSC.137, §10) are names, not claims.

Where a claim may come from. (1) The notebook's executed outputs: text, tables, printed lines.
(2) Its inputs: the number literals of its code cells, the values of the data files (`data/*.toml`)
and, for a claim written with a unit or a constant of a displayed equation, the number literals of
the library (`maneuverlib/`, its constants and formulas). A claim with a unit may also be any of these
after a change of unit prefix (x 1e3, 1e-3, 1e6, 1e-6), x 100 (a fraction as a percentage) or / 3600
(seconds as hours); a bare number may not (10^-9 does not match an input 1e-12).

The rounding. A claim written with s significant figures matches a number y when |y| rounded to s
significant figures equals the claim's size (signs are not compared: prose quotes sizes, tables
quote signed values). "about 400 km" thus matches a printed 397; "19.3 h" does not match 19.2.

The allow-list (numbers no cell can compute), kept short: years (four-digit integers 1900-2099
without a unit, in citations) and the three entries of ALLOWED below, each with its reason.
"""
import math
import re
import tokenize
from functools import cache
from io import StringIO
from pathlib import Path

import nbformat
import pytest
from executed import executed_notebook

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = ROOT / "notebooks"
LESSONS = sorted(p for p in NOTEBOOKS.glob("*.ipynb") if not p.name.startswith("00_"))

# (notebook stem or "*", claim as written): facts of the world outside the model, with their reason.
ALLOWED = {
    ("m1_full_scale_trial", "359°"): "an example of unwrapping a heading (359° -> 361°), not a result",
    ("m1_full_scale_trial", "361°"): "the same example",
    ("01_free_fall", "10^6"): "the range of validity Morrison publishes for his correlation",
}

UNIT = (r"(?:°/s|°|%|m/s|m²/s|kg/m³|kN|MN|km|mm|kg|min|deg/s|deg|s⁻¹|1/s|m|s|kn|L|N|h|g|t|px)"
        r"(?![A-Za-z²³])")
NUMBER = re.compile(
    r"(?<![\w.§\\^{/])"                     # not part of a name (A3.59, §10, x_1) or a LaTeX command
    r"(?P<sign>[-−+])?"
    r"(?P<num>\d{1,3}(?:[ ,]\d{3})+(?![\d])|\d+(?:\.\d+)?|\.\d+)"
    r"(?P<exp>(?:\s*(?:\\times|×|x)\s*10\^\{?[-−]?\d+\}?)|(?:e[-−+]?\d+))?"
    r"(?P<unit>\s*" + UNIT + r")?")
POWER_ALONE = re.compile(r"(?<![\w.])10\^\{?(?P<exp>[-−]?\d+)\}?")
OUT_NUMBER = re.compile(r"[-−+]?(?:\d{1,3}(?:,\d{3})+|\d+(?:\.\d+)?|\.\d+)(?:[eE][-+]?\d+)?")


def significant_figures(text):
    """Return the number of significant figures of a number as written (digits only, no sign)."""
    digits = text.replace(" ", "").replace(",", "")
    if "." in digits:
        return len(digits.replace(".", "").lstrip("0")) or 1
    return len(digits.lstrip("0").rstrip("0")) or 1


def rounds_to(value, claim, figures):
    """Return whether |value| rounded to `figures` significant figures equals |claim|."""
    value, claim = abs(value), abs(claim)
    if claim == 0:
        return value == 0
    if value == 0 or not math.isfinite(value):
        return False
    scale = 10 ** (math.floor(math.log10(claim)) - figures + 1)
    return math.isclose(round(value / scale) * scale, claim, rel_tol=1e-9)


def _strip_markdown(source):
    """Return markdown without inline code, link targets, HTML comments and the references section."""
    source = re.split(r"^#+\s*(?:\d+\.\s*)?References\b", source, flags=re.M)[0]
    source = re.sub(r"```.*?```", " ", source, flags=re.S)
    source = re.sub(r"`[^`]*`", " ", source)
    source = re.sub(r"\]\([^)]*\)", "]", source)
    return re.sub(r"<!--.*?-->", " ", source, flags=re.S)


def claims(markdown):
    """Return [(as written, value, significant figures)] of the numbers in markdown that make a claim."""
    text = _strip_markdown(markdown)
    found = []
    for m in NUMBER.finditer(text):
        num = m.group("num")
        value = float(num.replace(" ", "").replace(",", ""))
        exp = m.group("exp")
        if exp:
            value *= 10 ** int(re.search(r"[-−+]?\d+\}?$", exp).group().rstrip("}").replace("−", "-"))
        figures = significant_figures(num)
        if 1900 <= value <= 2099 and figures == 4 and not m.group("unit") and "." not in num:
            continue  # a year
        if figures >= 3 or m.group("unit") or exp:
            found.append((m.group().strip(), value, figures))
    for m in POWER_ALONE.finditer(text):
        start = m.start()
        if re.search(r"(?:\\times|×)\s*$", text[max(0, start - 8):start]):
            continue  # the mantissa's match above has it
        found.append((m.group(), 10.0 ** int(m.group("exp").replace("−", "-")), 1))
    return found


def _numbers_in(text):
    """Return the numbers in a text, as floats."""
    return [float(m.group().replace(",", "").replace("−", "-")) for m in OUT_NUMBER.finditer(text)]


def output_numbers(nb):
    """Return every number in the text outputs of an executed notebook."""
    values = []
    for cell in nb.cells:
        for output in cell.get("outputs", []):
            texts = [output.get("text", "")]
            for mime in ("text/plain", "text/html", "text/markdown", "text/latex"):
                texts.append(output.get("data", {}).get(mime, ""))
            for text in texts:
                text = "".join(text) if isinstance(text, list) else text
                values.extend(_numbers_in(re.sub(r"<[^>]+>", " ", text)))
    return values


def _code_literals(source):
    """Return the number literals of Python source (a cell or a module)."""
    values = []
    try:
        for tok in tokenize.generate_tokens(StringIO(source).readline):
            if tok.type == tokenize.NUMBER and not tok.string.lower().endswith("j"):
                values.append(float(int(tok.string.replace("_", ""), 0) if tok.string[:2].lower() in ("0x", "0o", "0b")
                                    else tok.string.replace("_", "")))
    except (tokenize.TokenError, IndentationError, SyntaxError):
        values.extend(_numbers_in(source))
    return values


@cache
def data_inputs():
    """Return the numbers of the data files (the ship, the balls, the records' headers)."""
    return tuple(v for path in sorted((ROOT / "data").rglob("*.toml"))
                 for v in _numbers_in(path.read_text(encoding="utf-8")))


@cache
def library_inputs():
    """Return the number literals of the library's modules (its constants and formulas)."""
    return tuple(v for path in sorted((ROOT / "maneuverlib").rglob("*.py"))
                 for v in _code_literals(path.read_text(encoding="utf-8")))


def scaled(values):
    """Return values with the unit changes the prose may apply to an input."""
    return [v * k for v in values for k in (1, 1e3, 1e-3, 1e6, 1e-6, 100, 1 / 3600)]


def unsupported_claims(source_nb, executed_nb, name):
    """Return the claims of a notebook's prose found neither in its outputs nor among its inputs.

    A claim without a unit in the text may come from the notebook's code and the data files; one with
    a unit, or a constant of a displayed equation ($$...$$), also from the library's literals.
    """
    outputs = output_numbers(executed_nb)
    own = [v for c in source_nb.cells if c.cell_type == "code" for v in _code_literals(c.source)]
    own += list(data_inputs())
    wide = own + list(library_inputs())
    bad = []
    for cell in source_nb.cells:
        if cell.cell_type != "markdown":
            continue
        display = " ".join(re.findall(r"\$\$.*?\$\$", cell.source, flags=re.S))
        text = re.sub(r"\$\$.*?\$\$", " ", cell.source, flags=re.S)
        found = [(c, True) for c in claims(display)] + [(c, False) for c in claims(text)]
        for (written, value, figures), in_equation in found:
            if (name, written) in ALLOWED or ("*", written) in ALLOWED:
                continue
            if any(rounds_to(v, value, figures) for v in outputs):
                continue
            # A change of unit only where a unit is written: 10^-9 does not match an input 1e-12.
            with_unit = bool(re.search(UNIT + r"$", written))
            inputs = scaled(wide) if with_unit else (wide if in_equation else own)
            if any(rounds_to(v, value, figures) for v in inputs):
                continue
            bad.append(written)
    return bad


@pytest.mark.parametrize("path", LESSONS, ids=[p.stem for p in LESSONS])
def test_every_number_in_the_prose_is_an_input_or_an_output(path):
    source = nbformat.read(path, as_version=4)
    bad = unsupported_claims(source, executed_notebook(path), path.stem)
    assert not bad, f"{path.name}: numbers in the prose that no cell prints and no input holds: {bad}"


def _fake_notebook(prose, code):
    """Return a notebook of one markdown cell and one code cell (outputs made by executing it later)."""
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(prose), nbformat.v4.new_code_cell(code)]
    return nb


def test_a_number_the_notebook_does_not_print_is_caught(tmp_path):
    path = tmp_path / "fake.ipynb"
    nbformat.write(_fake_notebook("The ball lands after 1.77 s and hits at 8.38 m/s, about 19.3 h later; "
                                  "the closed form agrees to $10^{-9}$.",
                                  "print(f'fall time {1.7689:.2f} s, speed {8.377:.3f} m/s, {69100 / 3600:.1f} h')\n"
                                  "rtol, atol = 1e-10, 1e-12"),
                   path)
    executed = executed_notebook(path)
    assert unsupported_claims(nbformat.read(path, as_version=4), executed, "fake") == ["19.3 h", "10^{-9}"]


@pytest.mark.parametrize("text, expected", [
    ("drift costs 152.8 % of R", [("152.8 %", 152.8, 4)]),
    ("about $10^{-9}$ and $6.3\\times10^{-5}$", [("6.3\\times10^{-5}", 6.3e-5, 2), ("10^{-9}", 1e-9, 1)]),
    ("ABS A3.59 and MSC.137(76), 2006; §10; Exercise 5", []),
    ("`modified(ship, scale={\"Nv\": 0.6})` and [the map](00_course.ipynb)", []),
    ("a 22 000 kN side force, 3-4 h", [("22 000 kN", 22000.0, 2), ("4 h", 4.0, 1)]),
])
def test_claims_are_read_as_written(text, expected):
    assert claims(text) == expected


def test_rounding_is_to_the_figures_written():
    assert rounds_to(397.2, 400, 1) and rounds_to(-18.2, 18, 2) and rounds_to(0.01036, 0.0104, 3)
    assert not rounds_to(19.2, 19.3, 3) and not rounds_to(0.9999, 100.0, 4)
