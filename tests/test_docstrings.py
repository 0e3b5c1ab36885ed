"""The public API is documented in numpydoc: every function of ``maneuverlib.__all__`` has a
Parameters section (one entry per parameter) and a Returns section; the trials have an Example."""
import inspect
import re

import pytest

import maneuverlib

FUNCTIONS = sorted(n for n in maneuverlib.__all__ if inspect.isfunction(getattr(maneuverlib, n)))
TRIALS = ["straight_run", "circle_test", "zigzag_test", "initial_turning_test", "crash_stop_test", "spiral_test",
          "reverse_spiral_test", "pullout_test", "steady_turn_curve", "evaluate"]


def sections(doc):
    """Return {section title: its text} of a numpydoc docstring (a title underlined with dashes)."""
    found, title = {}, None
    lines = inspect.cleandoc(doc or "").splitlines()
    for k, line in enumerate(lines):
        if k + 1 < len(lines) and re.fullmatch(r"-{3,}", lines[k + 1].strip()) and line.strip():
            title = line.strip()
            found[title] = []
        elif title and not re.fullmatch(r"-{3,}", line.strip()):
            found[title].append(line)
    return {t: "\n".join(body) for t, body in found.items()}


def documented_parameters(text):
    """Return the parameter names of a Parameters section ("name : type" lines, "a, b : type" too)."""
    names = []
    for line in text.splitlines():
        if m := re.match(r"^([A-Za-z_*][\w, *]*?)\s*:", line):
            names += [n.strip().lstrip("*") for n in m.group(1).split(",")]
    return names


def test_the_checks_read_a_numpydoc_docstring():
    doc = '''Return x.

    Parameters
    ----------
    a, b : float
        Two numbers.
    ship : Ship, optional

    Returns
    -------
    float
    '''
    found = sections(doc)
    assert set(found) == {"Parameters", "Returns"}
    assert documented_parameters(found["Parameters"]) == ["a", "b", "ship"]
    assert sections("Return x.") == {}


@pytest.mark.parametrize("name", FUNCTIONS)
def test_public_function_has_numpydoc_parameters_and_returns(name):
    function = getattr(maneuverlib, name)
    found = sections(function.__doc__)
    wanted = [p for p in inspect.signature(function).parameters]
    if wanted:
        assert "Parameters" in found, f"{name} has no numpydoc Parameters section"
        assert documented_parameters(found["Parameters"]) == wanted, name
    assert "Returns" in found, f"{name} has no numpydoc Returns section"


@pytest.mark.parametrize("name", TRIALS)
def test_each_trial_has_an_example(name):
    found = sections(getattr(maneuverlib, name).__doc__)
    assert ">>> " in found.get("Examples", ""), f"{name} has no Examples section"
