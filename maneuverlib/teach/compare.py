"""The comparison engine of the self-checks: run an answer and its reference, name the mistake.

A check evaluates the student's answer and the library's reference at a few states and returns a
:class:`CheckResult`: truthy when it passed, with a one-line ``message``. On a mismatch it first
compares the answer with typical mistakes and names the one it recognises; then it varies each
parameter in turn and names the ones the answer ignores. A blank answer (its placeholder raises
``NotImplementedError``) and an answer that hands the work to the library's own reference fail
with a message that says so. A check never raises: the cell's ``assert verdict, verdict.message``
shows the verdict, and nothing of this module.
"""
import dataclasses
import inspect
import math
import re
import types

import numpy as np

from ..ship import DERIVATIVE_NAMES, Derivatives, Ship, modified

PLACEHOLDER = "YOUR CODE HERE"  # the student edition's (and nbgrader's) mark of an unwritten answer
BLANK = " is not written yet - "  # the verdict on a blank answer: "<name> is not written yet - <hint>."
FAILED: dict = {}  # exercise name -> the verdict of its latest failed check (the cell guard names it)
RECORD: dict = {}  # exercise name -> what its check compared with (the graded release's hidden tests store it)
PASSED: dict = {}  # exercise name -> the answer (function) that passed its latest check
# exercise name -> the answer whose own part passed while it carries the mistake of an exercise it calls
# (error carried forward: the point is its own, the runs below still take the library's reference)
CARRIED: dict = {}


@dataclasses.dataclass(frozen=True)
class CheckResult:
    """The outcome of a check: passed, a one-line message, and the recognised mistake (if any)."""

    passed: bool
    message: str
    mistake: str = ""

    def __bool__(self):
        return self.passed

    def __repr__(self):
        return self.message


def passed(name, message, answer=None):
    """Return a passed CheckResult for exercise name, printing its message (a failed one is shown by the assert)."""
    FAILED.pop(name, None)
    CARRIED.pop(name, None)
    if answer is not None:
        PASSED[name] = answer
    print("✓ " + message)
    return CheckResult(True, message)


def carried(name, message, answer):
    """Return a passed CheckResult for an answer whose own part is right but which carries the mistake of an
    exercise it calls (that exercise's check has failed and names it): the runs below keep the reference."""
    FAILED.pop(name, None)
    PASSED.pop(name, None)
    CARRIED[name] = answer
    print("✓ " + message)
    return CheckResult(True, message, mistake="carried")


def failed(name, message, mistake=""):
    """Return a failed CheckResult for exercise name, remembered for the cells that depend on it."""
    FAILED[name] = message
    PASSED.pop(name, None)
    CARRIED.pop(name, None)
    return CheckResult(False, message, mistake)


def own_or_reference(name, reference):
    """Return the student's answer name if it passed its check (else reference), printing one line saying which."""
    answer = PASSED.get(name)
    if answer is not None:
        print(f"The runs below use your {name} (it passed its check).")
        return answer
    if name in CARRIED:
        print(f"The runs below use the library's reference in place of your {name}: its own part is right, but it "
              "carries the mistake of an exercise above (whose check names it).")
        return reference
    print(f"The runs below use the library's reference in place of your {name}: it has not passed its check yet.")
    return reference


# ---------------------------------------------------------------- blank and delegated answers

def hint_of(func):
    """Return the hint of an answer's placeholder: its ``# HINT:`` lines (or its exception's text)."""
    try:
        source = inspect.getsource(func)
    except (OSError, TypeError):
        return ""
    hints = [line.split("# HINT:", 1)[1].strip() for line in source.splitlines() if "# HINT:" in line]
    if hints:
        return " ".join(hints)
    match = re.search(r"raise NotImplementedError\(\s*[\"'](.+?)[\"']\s*\)", source)
    return match.group(1) if match else ""


def blank_message(name, func=None, error=None):
    """Return the verdict on an unwritten answer: what to write, never a bare colon."""
    hint = (str(error) if error is not None else "") or (hint_of(func) if func is not None else "")
    hint = hint.strip() or "write the lines marked YOUR CODE HERE in its cell and run that cell again"
    return f"{name}{BLANK}{hint.rstrip('.')}."


def library_names(func, module_names, seen):
    """Yield the names of the library objects of module_names that func reaches (code, globals, functions)."""
    if id(func) in seen:
        return
    seen.add(id(func))
    func = inspect.unwrap(func) if callable(func) else func
    owner = getattr(func, "__module__", "") or ""
    if owner.startswith(module_names):
        yield f"{owner}.{getattr(func, '__qualname__', getattr(func, '__name__', '?'))}"
        return
    if not hasattr(func, "__code__"):
        for inner in (getattr(func, "func", None), getattr(func, "__func__", None)):  # partial, method
            if inner is not None:
                yield from library_names(inner, module_names, seen)
        return
    codes, names, strings = [func.__code__], set(), []
    while codes:
        code = codes.pop()
        names.update(code.co_names + code.co_freevars)
        strings.extend(code.co_names)  # an import's module name is one of them
        for const in code.co_consts:
            if isinstance(const, types.CodeType):
                codes.append(const)
            elif isinstance(const, str):
                strings.append(const)
    for text in strings:
        if any(text == m or text.startswith(m + ".") for m in module_names):
            yield text  # an import inside the function
    scope = {**getattr(func, "__globals__", {}),
             **{n: c.cell_contents for n, c in zip(func.__code__.co_freevars, func.__closure__ or ())
                if filled(c)}}
    for name in names:
        value = scope.get(name)
        if isinstance(value, types.ModuleType):
            if value.__name__.startswith(module_names):
                reached = [a for a in names if callable(getattr(value, a, None))]
                yield f"{value.__name__}.{reached[0]}" if reached else value.__name__
        elif callable(value):
            yield from library_names(value, module_names, seen)


def filled(cell):
    """Return whether a closure cell holds a value."""
    try:
        return cell.cell_contents is not cell  # reading an empty cell raises
    except ValueError:
        return False


def delegation(func, modules):
    """Return the name of a library reference that func hands the work to ('' if none).

    ``modules`` hold the exercise's reference; the teaching aids (which hold the checks' own
    references) always count.
    """
    try:
        return next(library_names(func, prefixes(modules), set()), "")
    except Exception:  # an object inspect cannot read is not a delegation
        return ""


def prefixes(modules):
    """Return the module names an answer must not reach: modules' and the teaching aids' (the checks' own)."""
    return tuple(m if isinstance(m, str) else m.__name__ for m in modules) + (__package__,)


def delegation_message(name, target):
    """Return the verdict on an answer that calls the library's reference instead of computing it."""
    return (f"{name}: your answer calls the library's reference ({target}) instead of computing it - write "
            f"it yourself; an answer that delegates to the library scores 0.")


# ---------------------------------------------------------------- comparing functions

def numbers(output, keys=None):
    """Return an answer's output as numbers: with keys, the values of the dict it must be at those keys."""
    if keys is None:
        return output
    if not isinstance(output, dict):
        raise TypeError(f"it returns a {type(output).__name__}; return a dict with the keys {', '.join(keys)}")
    missing = [k for k in keys if k not in output]
    if missing:
        raise TypeError(f"the dict it returns has no key {', '.join(missing)} (it has {', '.join(map(str, output))})")
    return [output[k] for k in keys]


def evaluate(func, cases):
    """Return the list of outputs of func at the cases, as flat float arrays."""
    return [np.asarray(func(*args), dtype=float).ravel() for args in cases]


def keyed(func, keys):
    """Return func with its output (a dict) read at keys (func itself if keys is None)."""
    if keys is None:
        return func

    def values(*args):
        return numbers(func(*args), keys)
    return values


def same(a, b, rtol, atol):
    """Return whether two lists of outputs agree in shape and value."""
    return len(a) == len(b) and all(x.shape == y.shape and np.allclose(x, y, rtol=rtol, atol=atol)
                                    for x, y in zip(a, b))


# ---------------------------------------------------------------- error carried forward

def own_functions(student, names):
    """Return the notebook's functions names, from the globals the answer was defined in (None if one is missing)."""
    scope = getattr(student, "__globals__", {})
    own = [scope.get(n) for n in names]
    return own if all(callable(f) for f in own) else None


def with_reference_for(student, references, cases, keys=None):
    """Return student's outputs at cases (at keys, for a dict) with the notebook's functions named in references
    (name -> reference function) replaced by the references while it runs: what the answer gives when what it
    calls is right."""
    scope = student.__globals__
    saved = {name: scope[name] for name in references}
    try:
        scope.update(references)
        return [np.asarray(numbers(student(*c), keys), dtype=float).ravel() for c in cases]
    finally:
        scope.update(saved)


def carried_message(start, exercises):
    """Return the verdict of an answer whose own part is right and which carries the mistake of exercises."""
    names = " and ".join(exercises)
    checks = "their checks above name them" if len(exercises) > 1 else "its check above names it"
    return (f"point kept: {start}; the result carries the mistake of your {names} ({checks}) - fix {names} and run "
            "the cells from there again.")


def carry_forward(student, names, references, cases, rtol, atol, start, culprits, keys=None):
    """Return carry(got, expected) for :func:`compare`: the answer passes when, with the references in place of
    the notebook's functions names it calls, it gives the reference at cases. culprits() returns the exercises
    whose mistake it then carries (none: nothing to carry)."""
    def carry(_got, expected):
        exercises = culprits() if own_functions(student, names) is not None else []
        if not exercises:
            return ""
        if not same(with_reference_for(student, dict(zip(names, references)), cases, keys), expected, rtol, atol):
            return ""
        return carried_message(start, exercises)

    return carry



def parameter_names(func, count):
    """Return the names of the first count positional parameters of func (or 'argument k')."""
    try:
        names = [p.name for p in inspect.signature(func).parameters.values()
                 if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    except (TypeError, ValueError):
        names = []
    return [names[k] if k < len(names) else f"argument {k + 1}" for k in range(count)]


def _variations(value):
    """Return [(suffix, changed value)]: the parts of an argument that an answer could hard-code."""
    if isinstance(value, bool) or value is None:
        return []
    if isinstance(value, int | float | np.floating):
        return [("", float(value) * 1.3 + 0.1)]
    if isinstance(value, Ship):
        every = {name: 1.1 for name in DERIVATIVE_NAMES}  # not a, b, c: the ratios to R must move too
        return [(".L_m", modified(value, scale={"L_m": 1.1})),
                (".rho_kg_m3", modified(value, scale={"rho_kg_m3": 1.05})),
                (".m_prime", modified(value, scale={"m_prime": 1.1})),
                (".Iz_prime", modified(value, scale={"Iz_prime": 1.1})),
                (".derivatives", modified(value, scale=every))]
    if isinstance(value, Derivatives):
        return [(f".{f.name}", dataclasses.replace(value, **{f.name: getattr(value, f.name) * 1.1}))
                for f in dataclasses.fields(value) if isinstance(getattr(value, f.name), float)
                and getattr(value, f.name) != 0.0]
    if isinstance(value, np.ndarray) and value.ndim == 1 and value.size <= 8:
        out = []
        for k in range(value.size):
            changed = value.astype(float).copy()
            changed[k] = changed[k] * 1.1 + 0.05
            out.append((f"[{k}]", changed))
        return out
    return []


def ignored(student, reference, cases, expected, got, rtol, atol):
    """Return the labels of the parameters whose change moves the reference but not the answer."""
    labels = []
    for k, name in enumerate(parameter_names(student, len(cases[0]))):
        grouped = {}
        for c, case in enumerate(cases):
            for suffix, changed in _variations(case[k]):
                grouped.setdefault(suffix, []).append((c, case[:k] + (changed,) + case[k + 1:]))
        found, relevant = [], 0
        for suffix, varied in grouped.items():
            try:
                ref = evaluate(reference, [v for _, v in varied])
                mine = evaluate(student, [v for _, v in varied])
            except Exception:
                continue
            moved = [not same([r], [expected[c]], rtol, atol) for (c, _), r in zip(varied, ref)]
            relevant += any(moved)
            if any(moved) and same(mine, [got[c] for c, _ in varied], 1e-12, 0.0):
                found.append(name + suffix)
        # Every part of an argument ignored (e.g. the notebook's ship used instead of the argument): name it.
        labels.extend([name] if len(found) > 1 and len(found) == relevant else found)
    return labels


def ignores_message(name, labels):
    """Return the verdict for an answer that ignores the parameters labels."""
    what = f"the parameter {labels[0]}" if len(labels) == 1 else "the parameters " + ", ".join(labels)
    return (f"{name}: your function ignores {what} - its result does not change when the check changes "
            f"it; use the argument, not a constant or a variable of the notebook.")


def compare(name, student, reference, cases, mistakes, rtol=1e-6, atol=1e-9, describe=None, modules=(),
            diagnose=None, carry=None, keys=None):
    """Run student and reference at cases; recognise a mistake or an ignored parameter; return a CheckResult.

    ``modules`` hold the reference: an answer reaching into them is a delegation. ``diagnose(got)``
    may name the mistakes of a wrong answer part by part (a message, or '' to go on). ``carry(got,
    expected)`` may accept a wrong answer whose own part is right and whose error comes from an exercise
    it calls (a message for :func:`carried`, or ''); ``carry.spec`` is what the hidden test stores for it.
    With ``keys`` the answers return dicts, compared at those keys.
    """
    if not callable(student):
        return failed(name, f"{name}: expected a function, got {type(student).__name__} {student!r:.60}.")
    target = delegation(student, modules)
    if target:
        return failed(name, delegation_message(name, target), mistake="delegation")
    answer, reference = keyed(student, keys), keyed(reference, keys)
    mistakes = [(description, keyed(wrong, keys)) for description, wrong in mistakes]
    expected = evaluate(reference, cases)
    RECORD[name] = ("function", cases, expected, rtol, atol, prefixes(modules), getattr(carry, "spec", None), keys)
    try:
        got = evaluate(answer, cases)
    except Exception as error:  # blank, or a student's bug - its own, or of an exercise it calls (carried)
        message = _carried(carry, None, expected)
        if message:
            return carried(name, f"{name}: {message}", student)
        if isinstance(error, NotImplementedError):
            return failed(name, blank_message(name, student, error), mistake="blank")
        return failed(name, f"{name}: calling your function raised {type(error).__name__}: {error}")
    bad = [k for k, (a, b) in enumerate(zip(got, expected)) if not same([a], [b], rtol, atol)]
    if not bad:
        return passed(name, f"{name}: matches the reference at all {len(cases)} test states. Well done!", student)
    message = _carried(carry, got, expected)
    if message:
        return carried(name, f"{name}: {message}", student)
    for description, wrong in mistakes:
        try:
            wrong_out = evaluate(wrong, cases)
        except Exception:
            continue
        if same(got, wrong_out, rtol, atol):
            return failed(name, f"{name}: looks like {description}.", mistake=description)
    if diagnose is not None:
        try:
            found = diagnose(got)
        except Exception:  # an answer of the wrong shape: no part-by-part diagnosis
            found = ""
        if found:
            return failed(name, f"{name}: looks like {found}.", mistake=found)
    labels = ignored(answer, reference, cases, expected, got, rtol, atol)
    if labels:
        return failed(name, ignores_message(name, labels), mistake="ignores " + ", ".join(labels))
    k = bad[0]
    where = describe(cases[k]) if describe else f"test state {k}"
    return failed(name, f"{name}: differs from the reference at {where}: expected "
                        f"{np.round(expected[k], 6).tolist()}, got {np.round(got[k], 6).tolist()}.")


def _carried(carry, *answer):
    """Return carry's message on an answer, or '' (no carry, or nothing to carry)."""
    if carry is None:
        return ""
    try:
        return carry(*answer)
    except Exception:  # the exercise it calls does not run, or the answer itself does not
        return ""


def compare_value(name, value, expected, mistakes=(), rtol=2e-3, unit="", carry=None):
    """Check one number against the reference; name a recognised mistake; return a CheckResult.

    ``carry(number)`` may accept a number computed right from an exercise that is wrong (a message, or
    ''); ``carry.spec`` is what the hidden test stores for it.
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        return failed(name, f"{name}: expected a number, got {value!r:.60}.")
    if not math.isfinite(number):
        return failed(name, f"{name}: expected a finite number, got {number!r}.")
    RECORD[name] = ("value", float(expected), rtol, getattr(carry, "spec", None))
    if math.isclose(number, expected, rel_tol=rtol, abs_tol=1e-12):
        return passed(name, f"{name}: {number:.4g}{unit} agrees with the reference. Well done!")
    message = _carried(carry, number)
    if message:
        return carried(name, f"{name}: {number:.4g}{unit} - {message}", None)
    for description, wrong in mistakes:
        if math.isclose(number, wrong, rel_tol=rtol, abs_tol=1e-12):
            return failed(name, f"{name}: {number:.4g}{unit} looks like {description}.", mistake=description)
    off = 100 * (number / expected - 1) if expected else float("inf")
    return failed(name, f"{name}: {number:.4g}{unit} is {off:+.1f} % off the reference value.")
