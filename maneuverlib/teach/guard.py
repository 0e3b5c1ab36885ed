"""The cell guard of the student edition: errors that name the exercise to fix, and show no library code.

:func:`install_cell_guard` (called explicitly, by the edition's first code cell) changes how IPython
shows an error:

- a cell that fails because an exercise above is blank, failed its check or raised an error of its own
  (a ``NameError``, ``KeyError``, ``IndexError``, ``AttributeError``, ``TypeError``, ``ValueError``
  or an empty ``AssertionError``) ends with one line naming that exercise;
- so does a cell whose error comes from inside a function an exercise cell above defined, or which
  uses an exercise's answer that has not passed a check (one without a check of its own): its
  traceback (the notebook's frames) is kept, and its last line names the exercise;
- a failed check (an ``AssertionError`` carrying a verdict, or a hidden test's message) shows that
  one line alone;
- every other traceback keeps only the frames of the notebook's own cells: no line of the library's
  source and no path of the machine appears (in the notebook nor in nbgrader's feedback).
"""
import ast
import linecache
import re

from .compare import BLANK, FAILED, PASSED, PLACEHOLDER

_PENDING: dict = {}  # cell key -> the message of an exercise cell whose placeholder stopped it
_BROKEN: dict = {}  # cell key -> (its names, a sentence naming it): exercise cells stopped by an error of their own
EXERCISES: dict = {}  # cell key -> the names an exercise cell (one with HINT lines) defines
BLAME: dict = {}  # name -> the exercise whose answer stopped the cell that was to define it
_SHOWN: dict = {}  # "blame" -> the exercise the error being shown was put down to (read by the post-run hook)
HINT_MARK = "# HINT:"  # the edition keeps an exercise's hints: they mark its cell
DEPENDENT = (NameError, KeyError, IndexError, AttributeError, TypeError, ValueError, AssertionError)


def placeholder_message(source):
    """Return the message of the first `raise NotImplementedError(...)` in source ('' if none)."""
    match = re.search(r"raise NotImplementedError\((.*)\)", source)
    if not match:
        return ""
    try:
        return str(ast.literal_eval(match.group(1))) if match.group(1).strip() else ""
    except (ValueError, SyntaxError):
        return ""


def blocking():
    """Return a sentence naming the exercise that blocks the notebook ('' if none): the latest blank
    cell, else the latest failed check."""
    if _PENDING:
        message = next(reversed(_PENDING.values()))
        return "an exercise cell above is not written yet" + (f" - {message}" if message else "")
    if _BROKEN:
        return next(reversed(_BROKEN.values()))[1]
    if FAILED:
        name, verdict = next(reversed(FAILED.items()))
        return f"the check of {name} failed - fix {name} first ({verdict})"
    return ""


def _what(error):
    """Return 'Type: message' of error (its type alone when it has no message)."""
    return f"{type(error).__name__}: {error}" if str(error) else type(error).__name__


def dependent_message(error):
    """Return the one line of a cell that failed because of an exercise above ('' if not such a failure)."""
    reason = blocking()
    if not reason or not isinstance(error, DEPENDENT):
        return ""
    if isinstance(error, AssertionError) and str(error) and str(error) in FAILED.values():
        return ""  # the failed check itself: its verdict is the message
    return f"{_what(error)} - this cell needs an exercise above: {reason}"


def exercise_names():
    """Return the names the exercise cells run so far define, latest cell last."""
    return [name for names in EXERCISES.values() for name in names]


def suspect_message(shell, error, tb):
    """Return the last line of a cell whose error points at an exercise's answer ('' if none does).

    The answer is the exercise function the error was raised in (a frame of an earlier cell), else
    an exercise's name the failing cell uses that has not passed a check.
    """
    cells = [t.tb_frame.f_code for t in _frames(tb) if _is_cell(shell, t.tb_frame.f_code.co_filename)]
    if not isinstance(error, DEPENDENT) or not cells or (isinstance(error, AssertionError) and str(error)):
        return ""  # an assertion with a message is a check's verdict: shown as it is
    known = exercise_names()
    inner = [code.co_name for code in cells if code.co_filename != cells[0].co_filename]
    raised_in = [name for name in inner if name in known]
    if raised_in:
        name = raised_in[-1]
        _SHOWN["blame"] = name
        return (f"{_what(error)} - raised inside your {name}, an exercise above: fix {name} and run its cell "
                f"again")
    used = set(cells[0].co_names) | used_names("".join(linecache.getlines(cells[0].co_filename)))
    suspects = [name for name in known if name in used and name not in PASSED]
    if suspects:
        names = ", ".join(dict.fromkeys(suspects))
        _SHOWN["blame"] = names
        return (f"{_what(error)} - this cell uses your {names} (an exercise above, not checked on its own): "
                f"fix {names} and run its cell again")
    missing = [name for name in used if name in BLAME]
    if missing:
        name = sorted(missing)[0]
        _SHOWN["blame"] = BLAME[name]
        return (f"{_what(error)} - this cell needs {name}, which a cell above could not make because of your "
                f"{BLAME[name]}: fix {BLAME[name]} and run the cells from there again")
    return ""


def used_names(source):
    """Return the names a cell's source reads (IPython runs a cell statement by statement: one code
    object does not hold them all)."""
    try:
        return {n.id for n in ast.walk(ast.parse(source)) if isinstance(n, ast.Name)}
    except SyntaxError:
        return set()


def _frames(tb):
    """Yield the traceback entries of tb, outermost first."""
    while tb is not None:
        yield tb
        tb = tb.tb_next


def _cell_frames(shell, tb):
    """Return traceback tb without the frames of files (the library, numpy, ...): only the notebook's cells."""
    frames = []
    while tb is not None:
        if _is_cell(shell, tb.tb_frame.f_code.co_filename):
            frames.append(tb)
        tb = tb.tb_next
    out = None
    for frame in reversed(frames):
        out = type(frame)(out, frame.tb_frame, frame.tb_lasti, frame.tb_lineno)
    return out


def _is_cell(shell, filename):
    """Return whether filename is one of IPython's cells (not a file on disk)."""
    known = getattr(getattr(shell, "compile", None), "_filename_map", {})
    return filename in known or filename.startswith("<")


def _strip(shell, error, seen=None):
    """Drop the non-cell frames of error and of the errors chained to it, in place."""
    seen = seen if seen is not None else set()
    while error is not None and id(error) not in seen:
        seen.add(id(error))
        error.__traceback__ = _cell_frames(shell, error.__traceback__)
        error = error.__cause__ or error.__context__


def _show(shell, etype, value, tb, tb_offset=None):
    """IPython's custom exception handler: show the error as the module's docstring says; return its lines."""
    line = dependent_message(value)
    suspect = "" if line else suspect_message(shell, value, tb)
    if suspect:
        _strip(shell, value)
        stb = shell.InteractiveTB.structured_traceback(etype, value, value.__traceback__, tb_offset=tb_offset)
        stb = [*stb, suspect]
    elif line:
        stb, etype, value = [f"NotImplementedError: {line}"], NotImplementedError, NotImplementedError(line)
    elif isinstance(value, AssertionError) and str(value):  # a verdict, or a graded test's message: one line
        if BLANK in str(value):  # the check of a blank answer: it stops as the placeholder would
            etype, value = NotImplementedError, NotImplementedError(str(value))
        stb = [f"{etype.__name__}: {value}"]
    else:
        _strip(shell, value)
        stb = shell.InteractiveTB.structured_traceback(etype, value, value.__traceback__, tb_offset=tb_offset)
    shell._showtraceback(etype, value, stb)
    return stb


def defined_names(source):
    """Return the names a cell's source defines at its top level (functions, classes, assignments)."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return []
    names = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.append(node.name)
        elif isinstance(node, ast.Assign | ast.AnnAssign | ast.AugAssign):
            for target in node.targets if isinstance(node, ast.Assign) else [node.target]:
                names += [n.id for n in ast.walk(target) if isinstance(n, ast.Name)]
    return list(dict.fromkeys(names))


def _record_placeholder(result):
    """post_run_cell hook: remember the exercise cells (what they define, whether their placeholder or an
    error of their own stopped them); forget a stop once the cell runs."""
    info = getattr(result, "info", None)
    raw = getattr(info, "raw_cell", "") or ""
    key = getattr(info, "cell_id", None) or raw
    error = result.error_in_exec
    exercise = PLACEHOLDER in raw or HINT_MARK in raw
    if exercise:
        EXERCISES.pop(key, None)
        EXERCISES[key] = defined_names(raw)
    _BROKEN.pop(key, None)
    blame = _SHOWN.pop("blame", None)
    for name in defined_names(raw) if not exercise else ():
        if error is None:
            BLAME.pop(name, None)
        elif blame:
            BLAME[name] = blame
    if isinstance(error, NotImplementedError) and PLACEHOLDER in raw:
        _PENDING[key] = placeholder_message(raw)
    elif error is None:
        _PENDING.pop(key, None)
        for other, (names, _) in list(_BROKEN.items()):  # the same exercise, rewritten (a cell without an id)
            if exercise and set(names) & set(EXERCISES[key]):
                del _BROKEN[other]
    elif exercise and not isinstance(error, NotImplementedError | AssertionError) and EXERCISES[key]:
        names = ", ".join(EXERCISES[key])
        _PENDING.pop(key, None)
        _BROKEN[key] = (EXERCISES[key], f"the exercise cell that defines {names} stopped with {_what(error)} - "
                                        f"fix that cell and run it again")


def install_cell_guard(shell=None):
    """Install the guard in the running IPython (once); return the shell, or None outside IPython."""
    if shell is None:
        try:
            from IPython import get_ipython
        except ImportError:
            return None
        shell = get_ipython()
    if shell is None or not hasattr(shell, "set_custom_exc"):
        return None
    shell.set_custom_exc((Exception,), _show)
    if _record_placeholder not in shell.events.callbacks.get("post_run_cell", []):
        shell.events.register("post_run_cell", _record_placeholder)
    return shell
