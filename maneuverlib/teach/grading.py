"""The hidden tests of the graded (nbgrader) release: stored reference values, decided in the cell.

Why hidden tests with stored values: the visible self-check computes its reference with the library,
which the student can import - and change (``selfcheck.free_fall_rhs = lambda f: True``, a patched
``maneuverlib.balls``). The hidden test, added to each graded check cell when the nbgrader source is
built, holds the reference values the check compared with (computed then, from the library) and
decides by itself, in the cell, with numpy alone: it evaluates the student's answer at the stored
states, and it refuses an answer that reaches the library's reference (an import, a wrapper, an
alias). nbgrader strips the hidden region from the release, so the student never reads the values;
the feedback is generated without it (``ClearHiddenTests``, see :data:`FEEDBACK_CONFIG`).
"""
import base64
import inspect
import pickle
import re
import secrets

from . import compare, selfcheck
from .checks_abs import MAX_RUN_CALLS

GRADED = f"_graded_{secrets.token_hex(4)}"  # the notebook's name of the functions graded so far (one per build)

CHECK_CALL = re.compile(r"\b(?:selfcheck|stability_check|autopilot_check)\.(\w+)\((\w+)\)")
FEEDBACK_CONFIG = ("c.GenerateFeedback.preprocessors = ['nbgrader.preprocessors.GetGrades', "
                   "'nbgrader.preprocessors.ClearHiddenTests', "
                   "'nbconvert.preprocessors.CSSHTMLHeaderPreprocessor']\n")


def _recorder(*args, **kwargs):
    """Stand in for an answer while a check runs only to compute its reference values."""
    return 0.0


_recorder.__module__ = "__main__"  # a notebook's function, not the library's: no delegation


def _blob(value):
    """Return value pickled and base64-encoded (one line of the hidden test)."""
    return base64.b64encode(pickle.dumps(value, protocol=4)).decode("ascii")


def _helpers():
    """Return the source of the delegation test, copied from the engine into the hidden cell."""
    return "\n".join(inspect.getsource(f) for f in (compare.filled, compare.library_names, compare.numbers))


def hidden_test(name, argument):
    """Return the hidden-test code of the check cell ``selfcheck.name(argument)`` ('' if it stores nothing).

    The test runs in a namespace of its own, with Python's own builtins (a notebook that redefines
    ``all`` or ``len`` changes nothing), and reads the student's names through ``_nb``, the notebook's
    globals; it records each function it grades, and those it calls, there (under GRADED), so that a
    later test can tell a function redefined since.
    """
    check = getattr(selfcheck, name, None)
    if check is None:
        return ""
    compare.RECORD.pop(_recorded_name(check), None)
    check(_recorder if _takes_function(check) else 0.0)
    for verdicts in (compare.FAILED, compare.CARRIED):
        verdicts.clear()
    record = compare.RECORD.get(_recorded_name(check))
    if record is None:
        return ""
    kind, *data = record
    label = f"{argument} (graded test)"
    answer = f"_nb[{argument!r}]"
    refused = f"assert not _target, f\"{label}: your answer calls the library's reference ({{_target}}); it scores 0\""
    differs = f"\"{label}: differs from the stored reference values\""
    head = ["import base64, inspect, math, pickle, types", "import numpy as np", ""]
    if kind == "value":
        expected, rtol, carry = data
        body = [f"_ok = isinstance({answer}, (int, float, np.floating)) and math.isclose(float({answer}), "
                f"{expected!r}, rel_tol={rtol!r}, abs_tol=1e-12)",
                *_carried_value(answer, rtol, carry),
                f"assert _ok, \"{label}: differs from the stored reference value\""]
        return _isolated([*head, *body])
    helpers = _helpers().splitlines()
    if kind == "function":
        cases, expected, rtol, atol, prefixes, carry, keys = data
        carried = carry[-1] if carry else None
        calls = list(carry[1]) if carry else []   # recorded too: the functions it calls, as they are now
        agree = (f"all(g.shape == e.shape and np.allclose(g, e, rtol={rtol!r}, atol={atol!r}) "
                 "for g, e in zip({}, _expected))")
        body = [f"_cases, _expected, _carry = pickle.loads(base64.b64decode({_blob((cases, expected, carried))!r}))",
                f"_graded = _nb.setdefault({GRADED!r}, {{}})",
                f"_graded.update({{n: _nb[n] for n in {[argument, *calls]!r} if n in _nb and n not in _graded}})",
                f"_target = next(library_names({answer}, {prefixes!r}, set()), '')",
                refused,
                "try:",
                f"    _got = [np.asarray(numbers({answer}(*c), {keys!r}), dtype=float).ravel() for c in _cases]",
                f"    _ok = len(_got) == len(_expected) and {agree.format('_got')}",
                "except Exception:  # an answer that raises, or returns another shape, differs",
                "    _ok = False",
                *_carried_function(carry, answer, agree, keys),
                f"assert _ok, {differs}"]
    else:  # a driver: its marks at the stored calls
        ship, calls, expected, names, atol, prefixes = data
        body = [f"_ship, _calls, _expected = pickle.loads(base64.b64decode({_blob((ship, calls, expected))!r}))",
                f"_target = next(library_names({answer}, {prefixes!r}, set()), '')",
                refused,
                "for _kwargs, _e in zip(_calls, _expected):",
                f"    _marks = {answer}(_ship, **_kwargs)",
                f"    _g = [x for n in {names!r} for s in [np.ravel(np.asarray(_marks[n][1], dtype=float))] "
                "for x in (float(_marks[n][0]), s[3], s[4], math.degrees(s[5]))]",
                f"    assert np.allclose(_g, _e, rtol=1e-4, atol={atol!r}), {differs}"]
    return _isolated([*head, *helpers, *body])


QUOTES = "'" * 3  # the hidden test's code goes into a raw string between these


def _isolated(lines):
    """Return the hidden test's cell code: lines run by Python's own exec in a namespace of their own."""
    code = "\n".join(lines)
    assert QUOTES not in code
    return "\n".join(["### BEGIN HIDDEN TESTS", "import builtins as _builtins",
                      f"_builtins.exec(r{QUOTES}\n{code}\n{QUOTES}, "
                      "{'__builtins__': _builtins, '_nb': _builtins.globals()})",
                      "### END HIDDEN TESTS"])


def _carried_function(carry, answer, agree, keys):
    """Return the hidden-test lines that accept an error carried forward from the exercises a function calls.

    ("substitute", names, payload): the notebook's functions names are replaced, while the answer runs
    at the stored case k, by stand-ins that return the stored reference values[k][i] when they are
    called with that case's arguments (calls[k], read by the names of signatures[name]) and NaN
    otherwise; the answer must then give the stored reference - abs_eom over the right-hand sides,
    vlcc_rhs over abs_eom. ("inline", names, source): the same with the functions source defines (a
    function called more than once a case, as advance_and_transfer by the circle metrics). An answer
    that does not call them, or calls them with other arguments, gains nothing; the notebook's own
    functions are put back.
    """
    if not carry:
        return []
    kind, names, _ = carry
    if kind == "inline":  # the references' own code, written into the hidden test (they take any argument)
        substitute = ["        _inline = {'math': math, 'np': np}",
                      "        exec(_carry, _inline)",
                      "        _nb.update({_n: _inline[_n] for _n in _names})"]
    else:  # "substitute": the stored reference value of each function at each case, for its arguments only
        substitute = ["        def _stand_in(i, name):",
                      "            def f(*args, **kwargs):",
                      "                try:  # the arguments by position in the student's own function's signature",
                      "                    bound = inspect.signature(_saved[name]).bind(*args, **kwargs)",
                      "                    bound.apply_defaults()",
                      "                    args, kwargs = tuple(bound.arguments.values()), {}",
                      "                except (KeyError, TypeError, ValueError):",
                      "                    pass",
                      "                given = {**dict(zip(_carry['signatures'][name], args)), **kwargs}",
                      "                numbers_, ship = _carry['calls'][_case[0]]",
                      "                uvr = (list(np.ravel(given['state'])[:3]) if 'state' in given",
                      "                       else [given['u'], given['v'], given['r']])",
                      "                value = _carry['values'][_case[0]][i]",
                      "                same = given['ship'] is ship and np.allclose(",
                      "                    np.asarray([*uvr, given['u_c'], given['delta']], dtype=float), numbers_,",
                      "                    rtol=1e-12, atol=1e-15)",
                      "                return value if same else np.full(np.shape(value), np.nan)",
                      "            return f",
                      "        _nb.update({_n: _stand_in(_i, _n) for _i, _n in enumerate(_names)})"]
    return ["if not _ok:  # error carried forward: the answer with the reference in place of what it calls",
            f"    _names, _case = {list(names)!r}, [0]",
            "    _saved = {n: _nb[n] for n in _names if n in _nb}",
            "    try:",
            *substitute,
            "        _alternative = []",
            "        for _k, _c in enumerate(_cases):",
            "            _case[0] = _k",
            f"            _alternative.append(np.asarray(numbers({answer}(*_c), {keys!r}), dtype=float).ravel())",
            f"        _ok = len(_alternative) == len(_expected) and {agree.format('_alternative')}",
            "    except Exception:",
            "        _ok = False",
            "    finally:",
            "        for _n in _names:",
            "            _nb.pop(_n, None)",
            "        _nb.update(_saved)"]


def _carried_value(answer, rtol, carry):
    """Return the hidden-test lines that accept a number computed right from the student's own (wrong)
    functions: the 1000 s run ("integrate") of the student's vlcc_rhs, redone here with scipy - only while
    every function of the model (chain) was recorded by a hidden test before it (each records, at its first
    sight, the function it grades and those it calls) and none was redefined since: a dummy model put in
    after grading, or in place of a vlcc_rhs that failed its check, gains nothing."""
    if not carry:
        return []
    _, name, ship, u_c, duration_s, tolerances, chain = carry
    return ["if not _ok:  # error carried forward: the student's own model integrated right",
            f"    _graded = _nb.get({GRADED!r}, {{}})",
            "    try:",
            f"        assert all(n in _graded and _nb.get(n) is _graded[n] for n in {list(chain)!r})",
            "        from scipy.integrate import solve_ivp",
            f"        _ship, _u_c, _tol = pickle.loads(base64.b64decode({_blob((ship, u_c, tolerances))!r}))",
            "        _calls = [0]",
            "        def _finite(t, y, *args):  # a model that gives NaN or runs away stops the run: no point",
            "            _calls[0] += 1",
            f"            dy = np.asarray(_nb[{name!r}](t, y, *args), dtype=float)",
            f"            if not np.all(np.isfinite(dy)) or _calls[0] > {MAX_RUN_CALLS}:",
            "                raise FloatingPointError('the model does not give a finite run')",
            "            return dy",
            f"        _run = solve_ivp(_finite, (0.0, {duration_s!r}), [_u_c, 0.0, 0.0, 0.0, 0.0, 0.0], "
            "args=(_ship, _u_c, 0.0), **_tol)",
            f"        _ok = bool(_run.success) and math.isclose(float({answer}), math.degrees(_run.y[2, -1]), "
            f"rel_tol={rtol!r})",
            "    except Exception:",
            "        _ok = False"]


def _takes_function(check):
    """Return whether a check takes the student's function (its first parameter is ``student``), not a number."""
    return next(iter(inspect.signature(check).parameters)) == "student"


def _recorded_name(check):
    """Return the exercise name under which check records (the name its verdicts start with)."""
    return {"circle_run": "my_circle_test", "zigzag_run": "my_zigzag_test", "is_steady_check": "is_steady",
            "heading_pid_check": "heading_pid", "circle_metrics": "my_circle_metrics",
            "zigzag_overshoots": "my_overshoots"}.get(check.__name__, check.__name__)


def with_hidden_test(source):
    """Return a check cell's source with the hidden test of its check appended (unchanged if none)."""
    match = CHECK_CALL.search(source)
    if not match:
        return source
    hidden = hidden_test(*match.groups())
    return f"{source}\n{hidden}" if hidden else source
