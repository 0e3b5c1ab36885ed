"""The public API: what ``maneuverlib`` exports, and one error family for every refusal."""
import ast
from pathlib import Path

import pytest

import maneuverlib
from maneuverlib import (
                         InputError,
                         ModelValidityError,
                         RecordError,
                         evaluate,
                         pullout_test,
                         reverse_spiral_test,
                         spiral_test,
                         steady_turn_curve,
)
from maneuverlib.course.student import EditionError

PACKAGE = Path(maneuverlib.__file__).parent
PENDING: set[str] = set()  # files left to their owners' issues (none now)


def test_the_package_exports_what_a_user_needs():
    wanted = {"Ship", "SteadyTurnCurve", "TrialResult", "evaluate", "InputError", "RecordError", "circle_test",
              "zigzag_test", "spiral_test", "reverse_spiral_test", "pullout_test", "steady_turn_curve", "load_ship"}
    assert wanted <= set(maneuverlib.__all__)
    assert all(hasattr(maneuverlib, name) for name in maneuverlib.__all__)
    assert len(set(maneuverlib.__all__)) == len(maneuverlib.__all__)


@pytest.mark.parametrize("error", [RecordError, ModelValidityError, EditionError])
def test_every_refusal_is_an_input_error(error):
    assert issubclass(error, InputError) and issubclass(InputError, ValueError)
    assert maneuverlib.InputError is maneuverlib.validate.InputError


def _raised_value_errors(path):
    """Return the line numbers of `raise ValueError(...)` in a file."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Raise) and n.exc is not None
            and isinstance(n.exc, ast.Call) and getattr(n.exc.func, "id", None) == "ValueError"]


def test_no_module_raises_a_bare_value_error():
    found = {str(p.relative_to(PACKAGE.parent)): _raised_value_errors(p) for p in PACKAGE.rglob("*.py")}
    assert {k: v for k, v in found.items() if v and k not in PENDING} == {}


def test_the_check_finds_a_bare_value_error(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("def f():\n    raise ValueError('x')\n\n\ndef g():\n    raise InputError('y')\n")
    assert _raised_value_errors(path) == [2]


# The refusals that were bare ValueErrors: each now an InputError naming the parameter.
@pytest.mark.parametrize("call, name", [
    (lambda: spiral_test(rudder_steps_deg=[5, 0]), "rudder_steps_deg"),
    (lambda: pullout_test(rudder_deg=0), "rudder_deg"),
    (lambda: reverse_spiral_test(yaw_rates_deg_s=[]), "yaw_rates_deg_s"),
    (lambda: steady_turn_curve(yaw_rates_deg_s=[]), "yaw_rates_deg_s"),
    (lambda: evaluate(maneuverlib.data_path("trials", "synthetic_circle_35_port.csv"), "spiral"), "trial"),
])
def test_former_value_errors_are_input_errors(call, name):
    with pytest.raises(InputError, match=name) as caught:
        call()
    assert type(caught.value) is InputError and "\n" not in str(caught.value)
