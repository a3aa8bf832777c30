"""What a reader of a stored notebook sees before running anything: no errors, no stray outputs,
pictures for widgets (stored widget state), sliders whose stored value lies on their grid, every
figure checked for labels and legends in the cell that draws it, and exercises at the end."""

import json
import math
import re
from pathlib import Path

import pytest

from lexsdp_teach import plotting

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("[0-9][0-9]_*.ipynb"))


WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
STRAY = re.compile(
    r"^(-?\d+(\.\d*)?(e[-+]?\d+)?|np\.float64\(.*\)|\[?<(Figure|matplotlib|Axes|Axes3D)\b.*"
    r"|Text\(.*\)|\(?<Figure.*)$"
)
FIGURE_CHECKS = ("check_figure(",) + tuple(f"{name}(" for name in plotting.__all__)
MAX_BYTES = 1_000_000


def _load(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def _ids(paths):
    return [p.stem for p in paths]


def _source(cell) -> str:
    src = cell.get("source", "")
    return src if isinstance(src, str) else "".join(src)


def _text(data, key="text/plain") -> str:
    value = data.get(key, "")
    return (value if isinstance(value, str) else "".join(value)).strip()


@pytest.fixture(params=NOTEBOOKS, ids=_ids(NOTEBOOKS))
def notebook(request):
    path = request.param
    return path, _load(path)


def test_size_and_no_error_outputs(notebook):
    path, nb = notebook
    assert path.stat().st_size <= MAX_BYTES, "keep stored outputs small (animations on request)"
    errors = [
        o.get("ename")
        for c in nb["cells"]
        for o in c.get("outputs", [])
        if o.get("output_type") == "error"
    ]
    assert not errors, f"stored error outputs: {errors}"
    streams = [
        _text(o, "text")
        for c in nb["cells"]
        for o in c.get("outputs", [])
        if o.get("output_type") == "stream" and o.get("name") == "stderr"
    ]
    assert not [s for s in streams if "Traceback" in s or "Warning" in s], streams


def test_no_stray_outputs(notebook):
    _, nb = notebook
    stray = []
    for i, cell in enumerate(nb["cells"]):
        for out in cell.get("outputs", []):
            if out.get("output_type") != "execute_result":
                continue
            data = out.get("data", {})
            if WIDGET_VIEW in data or "text/html" in data or "image/png" in data:
                continue
            text = _text(data)
            if STRAY.match(text):
                stray.append((i, text[:40]))
    assert not stray, f"stray outputs (end the line with ';' or assign it): {stray}"


def test_cells_run_in_order_and_were_executed(notebook):
    _, nb = notebook
    counts = [
        c.get("execution_count")
        for c in nb["cells"]
        if c["cell_type"] == "code" and _source(c).strip()
    ]
    assert all(isinstance(n, int) for n in counts), "store the notebook executed"
    assert counts == sorted(counts), "run the notebook top to bottom before storing it"


def test_widgets_have_stored_state_on_their_grid(notebook):
    _, nb = notebook
    views = [
        o["data"][WIDGET_VIEW]["model_id"]
        for c in nb["cells"]
        for o in c.get("outputs", [])
        if WIDGET_VIEW in o.get("data", {})
    ]
    if not views:
        return
    state = nb.get("metadata", {}).get("widgets", {}).get(WIDGET_STATE, {}).get("state", {})
    missing = [m for m in views if m not in state]
    assert not missing, "widget state not stored: execute with store_widget_state=True"
    for model in state.values():
        attrs = model.get("state", {})
        name = model.get("model_name")
        if name not in ("FloatSliderModel", "IntSliderModel", "FloatLogSliderModel"):
            continue
        value, low, step = attrs["value"], attrs["min"], attrs["step"]
        if name == "FloatLogSliderModel":  # the grid is on the exponent
            value = math.log(value, attrs.get("base", 10.0))
        k = (value - low) / step
        assert abs(k - round(k)) < 1e-6, (
            f"slider {attrs.get('description')!r}: the stored value {value} is not on its grid "
            f"min + k*step ({low} + k*{step}, on the exponent for a log slider); the browser "
            "would snap it"
        )


def test_every_figure_is_checked(notebook):
    _, nb = notebook
    unchecked = []
    for i, cell in enumerate(nb["cells"]):
        draws = any(
            "image/png" in o.get("data", {}) or WIDGET_VIEW in o.get("data", {})
            for o in cell.get("outputs", [])
        )
        if draws and not any(name in _source(cell) for name in FIGURE_CHECKS):
            unchecked.append(i)
    assert not unchecked, (
        f"cells {unchecked} draw a figure without check_figure(fig) (lexsdp_teach.figures) or a "
        "plotting helper that checks it"
    )


def test_ends_with_checked_exercises(notebook):
    _, nb = notebook
    heads = [
        i
        for i, c in enumerate(nb["cells"])
        if c["cell_type"] == "markdown" and re.search(r"^#+ .*Exercises", _source(c), re.M)
    ]
    assert heads, "a notebook ends with exercises"
    rest = "".join(_source(c) for c in nb["cells"][heads[-1] :] if c["cell_type"] == "code")
    assert "lexsdp_teach.exercises" in "".join(_source(c) for c in nb["cells"])
    assert re.search(r"\bex\.check_\w+\(", rest) or "check_" in rest, "each exercise has a checker"


def test_stored_exercises_hold_stubs(notebook):
    """A stored exercise cell holds the student's stub: its checker says "no answer yet"."""
    _, nb = notebook
    heads = [
        i
        for i, c in enumerate(nb["cells"])
        if c["cell_type"] == "markdown" and re.search(r"^#+ .*Exercises", _source(c), re.M)
    ]
    answered = []
    for i, cell in enumerate(
        nb["cells"][heads[-1] :] if heads else [], start=heads[-1] if heads else 0
    ):
        if cell["cell_type"] != "code" or not re.search(r"\bex\.check_\w+\(", _source(cell)):
            continue
        text = "".join(
            _text(o, "text") for o in cell.get("outputs", []) if o.get("output_type") == "stream"
        )
        if "no answer yet" not in text or "Correct" in text:
            answered.append(i)
    assert not answered, (
        f"cells {answered}: a stored exercise shows more than 'no answer yet'; store the stub "
        "(return None / None), never an answer"
    )
