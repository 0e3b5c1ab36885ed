"""The cell guard of the student edition: errors that name the exercise to fix, and show no library code.

:func:`install_cell_guard` (called explicitly, by the edition's first code cell) changes how IPython
shows an error:

- a cell that fails because an exercise above is blank or failed its check (a ``NameError``,
  ``KeyError``, ``IndexError``, ``AttributeError``, ``TypeError``, ``ValueError`` or an empty
  ``AssertionError``) ends with one line naming that exercise;
- a failed check (an ``AssertionError`` carrying a verdict, or a hidden test's message) shows that
  one line alone;
- every other traceback keeps only the frames of the notebook's own cells: no line of the library's
  source and no path of the machine appears (in the notebook nor in nbgrader's feedback).
"""
import ast
import re

from .compare import BLANK, FAILED, PLACEHOLDER

_PENDING: dict = {}  # cell key -> the message of an exercise cell whose placeholder stopped it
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
    if FAILED:
        name, verdict = next(reversed(FAILED.items()))
        return f"the check of {name} failed - fix {name} first ({verdict})"
    return ""


def dependent_message(error):
    """Return the one line of a cell that failed because of an exercise above ('' if not such a failure)."""
    reason = blocking()
    if not reason or not isinstance(error, DEPENDENT):
        return ""
    if isinstance(error, AssertionError) and str(error) and str(error) in FAILED.values():
        return ""  # the failed check itself: its verdict is the message
    what = f"{type(error).__name__}: {error}" if str(error) else type(error).__name__
    return f"{what} - this cell needs an exercise above: {reason}"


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
    if line:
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


def _record_placeholder(result):
    """post_run_cell hook: remember exercise cells stopped by their placeholder, forget them once they run."""
    info = getattr(result, "info", None)
    raw = getattr(info, "raw_cell", "") or ""
    key = getattr(info, "cell_id", None) or raw
    if isinstance(result.error_in_exec, NotImplementedError) and PLACEHOLDER in raw:
        _PENDING[key] = placeholder_message(raw)
    elif result.error_in_exec is None:
        _PENDING.pop(key, None)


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
