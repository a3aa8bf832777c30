"""The README's example runs and shows what it claims: the strict hierarchy keeps the top
levels exact where the weighted QP trades them off."""

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_example(capsys):
    code = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)[0]
    scope: dict = {}
    exec(code, scope)  # noqa: S102 - the README's own example
    out = capsys.readouterr().out
    assert out.count("\n") == 3 and out.startswith("wqp")
    sol = scope["sol"]  # the last one, lexsdp
    np.testing.assert_allclose(sol.x, [0.2, 0.8, 0.0], atol=1e-7)
    assert sol.costs[1] < 1e-12
