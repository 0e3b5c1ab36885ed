"""The examples in the library's docstrings run and print what they say (``doctest`` over every
module of the physics, ``maneuverlib/*.py`` and ``maneuverlib/records/``). A trial's example that takes
more than about a second is marked slow."""
import doctest
import importlib
import pkgutil

import pytest

import maneuverlib
import maneuverlib.records

SLOW = {"maneuverlib.stability_trials.spiral_test", "maneuverlib.stability_trials.reverse_spiral_test"}


def _modules():
    """Return the physics modules: the package's own and the records package's (not teach, course, cli)."""
    names = [f"maneuverlib.{m.name}" for m in pkgutil.iter_modules(maneuverlib.__path__) if not m.ispkg]
    names += [f"maneuverlib.records.{m.name}" for m in pkgutil.iter_modules(maneuverlib.records.__path__)]
    return [importlib.import_module(n) for n in sorted(names) if not n.endswith("__main__")]


def _examples():
    """Return pytest params, one per docstring with examples, keyed by its qualified name."""
    finder = doctest.DocTestFinder(exclude_empty=True)
    found = {}
    for module in _modules():
        for test in finder.find(module):
            # A name re-exported by another module is tested once, where it is defined.
            if test.examples and test.name.startswith(module.__name__ + ".") and test.name not in found:
                found[test.name] = test
    return [pytest.param(t, id=name, marks=[pytest.mark.slow] if name in SLOW else [])
            for name, t in sorted(found.items())]


EXAMPLES = _examples()


def test_the_trials_examples_are_collected():
    names = {p.id for p in EXAMPLES}
    for trial in ("maneuvers.circle_test", "maneuvers.zigzag_test", "crash_stop.crash_stop_test",
                  "stability_trials.pullout_test", "steady_turn.steady_turn_curve", "steady_hold.is_steady"):
        assert f"maneuverlib.{trial}" in names, trial


@pytest.mark.parametrize("test", EXAMPLES)
def test_docstring_example_prints_what_it_shows(test):
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    output = []
    result = runner.run(test, out=output.append)
    assert result.failed == 0, "".join(output)
