"""What the stored notebooks' exercise cells print: shared by the checker tests."""

import json
import re
from pathlib import Path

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
