"""Shared by the checker tests: what the stored notebooks' exercise cells print, and the tests
that no feedback shows an expected number."""

import json
import re
from pathlib import Path

import numpy as np

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def stored_exercise_outputs(name: str) -> list[str]:
    """The printed outputs of the stored notebook's exercise cells (after the last heading)."""
    cells = json.loads((NOTEBOOKS / name).read_text(encoding="utf-8"))["cells"]
    head = max(
        i
        for i, c in enumerate(cells)
        if c["cell_type"] == "markdown"
        and re.search(r"^#+ .*Exercises", "".join(c["source"]), re.M)
    )
    return [
        "".join(o.get("text", ""))
        for c in cells[head:]
        for o in c.get("outputs", [])
        if o.get("output_type") == "stream"
    ]


def assert_stubs_say_only_no_answer_yet(name: str, checks: list, capsys) -> None:
    """One finding per stored exercise output, "no answer yet", and the very text each checker
    prints today for a stub (a stored output left over from an older checker fails here)."""
    outputs = stored_exercise_outputs(name)
    assert len(outputs) == len(checks)
    for text, check in zip(outputs, checks, strict=True):
        problems = [line for line in text.splitlines() if line.startswith("  - ")]
        assert len(problems) == 1 and problems[0].startswith("  - no answer yet"), text
        check(lambda *args: None)
        assert text == capsys.readouterr().out, text


def shown(number: str, text: str) -> bool:
    """True when ``number`` appears in ``text`` as a whole number, not inside a longer one."""
    return re.search(rf"(?<![\d.]){re.escape(number)}(?!\d)", text) is not None


def printed_none_of(text: str, values) -> None:
    """Fail when ``text`` shows any of ``values`` in a usual format (3 significant digits on)."""
    for v in np.ravel(values):
        for form in (f"{v:.3f}", f"{v:.4g}", f"{v:g}"):
            if len(form.strip("-0.")) >= 3:
                assert form not in text, f"the feedback shows the expected value {form}"
