r"""The course in a real browser: ``python tests/browser_check.py``.

Starts JupyterLab on 127.0.0.1 (a free port, a random token, its own settings and trust
database in a temporary folder, serving copies of the notebooks so nothing in the checkout is
saved over), drives Debian's Chromium through Playwright, and checks, for notebooks 01, 03, 08
and 10 (or those named with ``--notebooks``):

* first view: after ``jupyter trust`` (the README's set-up does it), every stored widget shows
  as its controls and its stored figure before anything runs;
* Run All finishes with no error output in any cell;
* every widget renders as controls, and moving each slider (the first with the mouse, the
  others with the keyboard) or picking another entry of each drop-down changes its output;

then opens every page of the built website (``site/_build/html``; ``--site``) from the file
system with every network request blocked, and checks that its figures load, its equations
render with no MathJax error, and its stored widgets show their controls and figures (a page
whose notebook stores no widget state is skipped, or fails with ``--require-widget-state``).

It stops every process it started, prints one line per check and a closing
``N passed, M failed`` line, and exits non-zero when a check failed. This file is not collected
by pytest (it needs a browser and takes minutes); ``.ci/run`` runs it as its own step.
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_NOTEBOOKS = ("01", "03", "08", "10")
CHROMIUM = "/usr/bin/chromium"
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"

# Bounded waits, generous for a loaded 2-core machine.
SERVER_START_S = 180
PAGE_READY_S = 180
FIRST_VIEW_S = 120
RUN_ALL_S = 900
WIDGET_UPDATE_S = 240
SITE_PAGE_S = 60

# The notebook panel of ``path``, looked up in JupyterLab (exposed with expose_app_in_browser).
PANEL_JS = """
const panelOf = (path) => Array.from(window.jupyterapp.shell.widgets('main'))
    .find((w) => w.context && w.context.path === path);
"""


# A widget is shown when it has its controls and its output: figures that loaded, or text.
WIDGET_SHOWN_JS = """
const widgetShown = (e) => {
    const out = e.querySelector('.widget-output');
    if (!out || !e.querySelector('.noUi-handle, select, .widget-toggle-button')) return false;
    const images = Array.from(out.querySelectorAll('img'));
    return images.length ? images.every((i) => i.complete && i.naturalWidth > 0)
                         : out.innerText.trim().length > 0;
};
"""


@dataclass
class Report:
    passed: int = 0
    failed: int = 0
    skipped: int = 0
    failures: list[str] = field(default_factory=list)
    start: float = field(default_factory=time.monotonic)

    def check(self, ok: bool, what: str, detail: str = "") -> bool:
        line = f"{'PASS' if ok else 'FAIL'} {what}" + (f": {detail}" if detail else "")
        print(f"{line} [{time.monotonic() - self.start:.0f} s]", flush=True)
        if ok:
            self.passed += 1
        else:
            self.failed += 1
            self.failures.append(line)
        return ok

    def skip(self, what: str, why: str) -> None:
        print(f"SKIP {what}: {why}", flush=True)
        self.skipped += 1


def stored_notebook(path: Path) -> dict:
    """What the notebook file holds: widget views, their stored state, images, math."""
    notebook = json.loads(path.read_text(encoding="utf-8"))
    views, images = 0, 0
    for cell in notebook["cells"]:
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            views += WIDGET_VIEW in data
            images += WIDGET_VIEW not in data and "image/png" in data
    state = notebook["metadata"].get("widgets", {}).get(WIDGET_STATE, {}).get("state", {})
    text = "".join("".join(c["source"]) for c in notebook["cells"] if c["cell_type"] == "markdown")
    return {"views": views, "state": len(state), "images": images, "math": "$" in text}


# ------------------------------------------------------------------------ JupyterLab server
def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def children_of(pid: int) -> list[int]:
    """Every live descendant of ``pid`` (Linux /proc), kernels included."""
    parents: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parents.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, todo = [], [pid]
    while todo:
        for child in parents.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


class JupyterLab:
    """A JupyterLab server of its own, on 127.0.0.1 with a token, stopped by :meth:`stop`."""

    def __init__(self, workdir: Path, env: dict[str, str]) -> None:
        self.port = free_port()
        self.token = secrets.token_hex(16)
        self.url = f"http://127.0.0.1:{self.port}"
        settings = workdir / "lab-settings" / "@jupyterlab" / "apputils-extension"
        settings.mkdir(parents=True)
        # No news or update toasts over the notebook.
        (settings / "notification.jupyterlab-settings").write_text(
            json.dumps({"fetchNews": "false", "checkForUpdates": False})
        )
        # Every cell in the page, not only those scrolled into view, so each output is checked.
        notebook_settings = workdir / "lab-settings" / "@jupyterlab" / "notebook-extension"
        notebook_settings.mkdir(parents=True)
        (notebook_settings / "tracker.jupyterlab-settings").write_text(
            json.dumps({"windowingMode": "none"})
        )
        self.log = (workdir / "jupyterlab.log").open("w")
        self.process = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "jupyterlab",
                "--no-browser",
                "--ip=127.0.0.1",
                f"--port={self.port}",
                "--ServerApp.port_retries=0",
                f"--IdentityProvider.token={self.token}",
                f"--ServerApp.root_dir={workdir}",
                "--LabApp.expose_app_in_browser=True",
                f"--LabApp.user_settings_dir={workdir / 'lab-settings'}",
                f"--LabApp.workspaces_dir={workdir / 'workspaces'}",
                "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
                "--LabApp.news_url=None",
                "--allow-root",
                "--ServerApp.terminals_enabled=False",
            ],
            cwd=workdir,
            env=env,
            stdout=self.log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )

    def wait_ready(self) -> bool:
        deadline = time.monotonic() + SERVER_START_S
        while time.monotonic() < deadline and self.process.poll() is None:
            try:
                with urllib.request.urlopen(f"{self.url}/api/status?token={self.token}", timeout=5):
                    return True
            except OSError:
                time.sleep(1)
        return False

    def log_tail(self) -> str:
        self.log.flush()
        return Path(self.log.name).read_text()[-600:]

    def stop(self) -> list[int]:
        """Shut the server and its kernels down; return the processes that had to be killed."""
        started = children_of(self.process.pid)
        if self.process.poll() is None:
            request = urllib.request.Request(
                f"{self.url}/api/shutdown",
                method="POST",
                headers={"Authorization": f"token {self.token}"},
            )
            try:
                urllib.request.urlopen(request, timeout=10).close()
            except OSError:
                self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=60)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(timeout=30)
        killed = []
        for pid in started:
            try:
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            except ProcessLookupError:
                pass
        self.log.close()
        return killed


# ------------------------------------------------------------------------ notebook checks
def wait_js(page, expression: str, arg: object, timeout_s: float) -> bool:
    try:
        page.wait_for_function(expression, arg=arg, timeout=timeout_s * 1000, polling=500)
        return True
    except Exception:  # Playwright's TimeoutError, or the page went away
        return False


def output_signature(interact) -> str:
    return interact.evaluate(
        """(el) => { const out = el.querySelector('.widget-output');
                     if (!out) return '';
                     return Array.from(out.querySelectorAll('img')).map((i) => i.src).join('|')
                            + '#' + out.innerText; }"""
    )


def widget_errors(interact) -> str:
    return interact.evaluate(
        """(el) => Array.from(el.querySelectorAll(
                 '.widget-output [data-mime-type="application/vnd.jupyter.stderr"]'))
             .map((e) => e.innerText).filter((t) => /Traceback|Error/.test(t))
             .map((t) => {
                 // The frames that name a file and the exception's own line say what broke.
                 const lines = t.split('\\n').map((l) => l.trimEnd()).filter((l) => l.trim());
                 const frames = lines.filter((l) => /^(File |Cell In)/.test(l.trim()));
                 return [...frames.slice(-4), lines[lines.length - 1]].join(' / ');
             })
             .join(' | ').slice(0, 900)"""
    )


def check_notebook(page, lab: JupyterLab, name: str, stored: dict, report: Report) -> None:
    path = f"notebooks/{name}"
    tag = name.split("_")[0]
    page_errors: list[str] = []
    page.on("pageerror", lambda error: page_errors.append(str(error)))
    page.goto(f"{lab.url}/lab/tree/{path}?token={lab.token}&reset")
    ready = wait_js(
        page,
        PANEL_JS
        + """(path) => { const p = panelOf(path);
            return !!p && p.context.isReady
                && p.sessionContext.session?.kernel?.status === 'idle'; }""",
        path,
        PAGE_READY_S,
    )
    if not report.check(ready, f"nb{tag} opens in JupyterLab with an idle kernel"):
        return
    panel = page.locator(".jp-NotebookPanel:not(.lm-mod-hidden)").first

    # First view, before anything runs: the stored widgets, as controls with their output.
    views = panel.locator(".widget-interact")
    shown = wait_js(
        page,
        WIDGET_SHOWN_JS
        + """([n]) => { const v = document.querySelectorAll(
                '.jp-NotebookPanel:not(.lm-mod-hidden) .jp-OutputArea-output .widget-interact');
            return v.length >= n && Array.from(v).every(widgetShown); }""",
        [stored["views"]],
        FIRST_VIEW_S,
    )
    as_text = panel.get_by_text("interactive(children=").count()
    report.check(
        stored["views"] > 0 and shown and as_text == 0,
        f"nb{tag} first view shows the {stored['views']} stored widget(s) with their output",
        f"{views.count()} rendered, {as_text} shown as interactive(children=...) text",
    )

    # Run All, then wait until every code cell has run and the kernel is idle again.
    start = time.monotonic()
    page.evaluate(
        PANEL_JS
        + """(path) => { const p = panelOf(path);
            window.jupyterapp.shell.activateById(p.id);
            window.jupyterapp.commands.execute('notebook:run-all-cells'); }""",
        path,
    )
    page.wait_for_timeout(2000)
    done = wait_js(
        page,
        PANEL_JS
        + """(path) => { const p = panelOf(path);
            const code = p.content.widgets.filter((c) => c.model.type === 'code'
                                                   && c.model.sharedModel.getSource().trim());
            const running = Array.from(p.node.querySelectorAll('.jp-InputPrompt'))
                .some((e) => e.textContent.includes('*'));
            return !running && code.every((c) => c.model.executionCount !== null)
                && p.sessionContext.session?.kernel?.status === 'idle'; }""",
        path,
        RUN_ALL_S,
    )
    elapsed = time.monotonic() - start
    errors = page.evaluate(
        PANEL_JS
        + """(path) => panelOf(path).content.widgets.flatMap((c, i) =>
            c.model.type !== 'code' ? [] : c.model.outputs.toJSON()
              .filter((o) => o.output_type === 'error')
              .map((o) => `cell ${i}: ${o.ename}: ${o.evalue}`.slice(0, 200)))""",
        path,
    )
    report.check(done, f"nb{tag} Run All finishes", f"{elapsed:.0f} s")
    report.check(not errors, f"nb{tag} no cell shows an error", "; ".join(errors))

    # Every widget after the run: controls and a figure; each control moves its output.
    interacts = panel.locator(".widget-interact")
    count = interacts.count()
    report.check(
        count >= stored["views"] > 0,
        f"nb{tag} every widget renders as controls after the run",
        f"{count} interactive widget(s), {stored['views']} stored",
    )
    used_mouse = False
    for k in range(count):
        interact = interacts.nth(k)
        interact.scroll_into_view_if_needed()
        controls = interact.locator(".widget-slider, .widget-dropdown, .widget-toggle-buttons")
        for j in range(controls.count()):
            control = controls.nth(j)
            label = (control.locator(".widget-label").first.text_content() or "").strip() or f"#{j}"
            before = output_signature(interact)
            how = move_control(page, control, mouse=not used_mouse)
            used_mouse = used_mouse or how == "mouse"
            changed = wait_js(
                page,
                WIDGET_SHOWN_JS
                + """([el, before]) => { const out = el.querySelector('.widget-output');
                    if (!out) return false;
                    const now = Array.from(out.querySelectorAll('img')).map((i) => i.src)
                        .join('|') + '#' + out.innerText;
                    return now !== before && widgetShown(el); }""",
                [interact.element_handle(), before],
                WIDGET_UPDATE_S,
            )
            problem = widget_errors(interact)
            report.check(
                changed and not problem,
                f"nb{tag} widget {k + 1} {label!r}: moving it ({how}) changes its output",
                problem,
            )
    report.check(
        not page_errors, f"nb{tag} no script error in the page", "; ".join(page_errors)[:300]
    )
    page.evaluate(
        PANEL_JS
        + """async (path) => { const p = panelOf(path);
            await p.sessionContext.shutdown(); p.dispose(); }""",
        path,
    )


def move_control(page, control, *, mouse: bool) -> str:
    """Change one control's value as a student would; return how it was done."""
    buttons = control.locator(".widget-toggle-button")
    if buttons.count():
        buttons.locator(":scope:not(.mod-active)").first.click()
        return "clicked another button"
    select = control.locator("select")
    if select.count():
        options = select.locator("option").all_inner_texts()
        current = select.evaluate("(s) => s.options[s.selectedIndex].text")
        select.select_option(label=next(o for o in options if o != current))
        return "picked another entry"
    handle = control.locator(".noUi-handle").first
    now = float(handle.get_attribute("aria-valuenow") or 0)
    top = float(handle.get_attribute("aria-valuemax") or 0)
    towards_max = now < top
    if mouse:
        box = control.locator(".noUi-base, .slider").first.bounding_box()
        grip = handle.bounding_box()
        if box and grip:
            x, y = grip["x"] + grip["width"] / 2, grip["y"] + grip["height"] / 2
            target = box["x"] + box["width"] * (0.8 if towards_max else 0.2)
            page.mouse.move(x, y)
            page.mouse.down()
            page.mouse.move(target, y, steps=8)
            page.mouse.up()
            return "mouse"
    handle.press("ArrowRight" if towards_max else "ArrowLeft")
    return "keyboard"


# ------------------------------------------------------------------------ website checks
def check_site(
    browser, html: Path, sources: dict[str, dict], report: Report, strict_state: bool
) -> None:
    context = browser.new_context()
    blocked: list[str] = []

    def block_network(route) -> None:
        if route.request.url.startswith("file:"):
            route.continue_()
        else:
            blocked.append(route.request.url)
            route.abort()

    context.route("**/*", block_network)
    page = context.new_page()
    pages = [
        "index.html",
        "equations.html",
        "environment.html",
        "api.html",
        "api/lexsdp_teach.api.html",
    ]
    pages += [f"notebooks/{name}.html" for name in sorted(sources)]
    for name in pages:
        stored = sources.get(Path(name).stem, {})
        errors: list[str] = []
        page.on("pageerror", lambda error, errors=errors: errors.append(str(error)))
        target = html / name
        if not report.check(target.is_file(), f"site {name} exists"):
            continue
        page.goto(target.as_uri())
        page.wait_for_load_state("load")
        typeset = True
        if page.locator('script[src*="mathjax"]').count():
            typeset = wait_js(page, "() => window.MathJax?.startup?.promise", None, SITE_PAGE_S)
            typeset = typeset and page.evaluate("() => MathJax.startup.promise.then(() => true)")
        found = page.evaluate(
            """() => ({
                images: document.querySelectorAll('.cell_output img, .output img').length,
                broken: Array.from(document.images).filter((i) => !i.complete
                                                         || i.naturalWidth === 0).length,
                math: document.querySelectorAll('mjx-container').length,
                mathErrors: document.querySelectorAll('mjx-merror').length,
                rawMath: Array.from(document.querySelectorAll('.math'))
                              .filter((m) => !m.querySelector('mjx-container')).length,
            })"""
        )
        detail = (
            f"{found['images']} figure(s), {found['math']} equation(s); "
            f"{found['broken']} broken image(s), {found['mathErrors']} math error(s), "
            f"{found['rawMath']} untypeset"
        )
        ok = (
            typeset
            and found["broken"] == 0
            and found["mathErrors"] == 0
            and found["rawMath"] == 0
            and found["images"] >= stored.get("images", 0)
            and (found["math"] > 0 or not stored.get("math", False))
            and not errors
        )
        report.check(
            ok,
            f"site {name} shows its figures and equations",
            detail + ("; " + "; ".join(errors)[:200] if errors else ""),
        )
        if not stored.get("views"):
            continue
        if not stored["state"]:
            what, why = (
                f"site {name} shows its stored widgets",
                "the notebook stores no widget state",
            )
            if strict_state:
                report.check(False, what, why)
            else:
                report.skip(what, why + " (--require-widget-state makes this a failure)")
            continue
        rendered = wait_js(
            page,
            WIDGET_SHOWN_JS
            + """([n]) => { const w = document.querySelectorAll('.widget-interact');
                return w.length >= n && Array.from(w).every(widgetShown); }""",
            [stored["views"]],
            SITE_PAGE_S,
        )
        report.check(
            rendered,
            f"site {name} shows its {stored['views']} stored widget(s)",
            f"{page.locator('.widget-interact').count()} rendered",
        )
    report.check(
        not blocked, "site pages load nothing from the network", ", ".join(sorted(set(blocked))[:5])
    )
    context.close()


def trust_notebooks(workdir: Path, env: dict[str, str], report: Report) -> None:
    """Trust the copies as the README's set-up does, in this run's own trust database."""
    trust = subprocess.run(
        [sys.executable, "-m", "jupyter", "trust", *sorted((workdir / "notebooks").glob("*"))],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    report.check(
        trust.returncode == 0, "jupyter trust signs the notebooks", trust.stderr.strip()[-200:]
    )


def check_notebooks_in_lab(browser, lab: JupyterLab, chosen: list[Path], report: Report) -> None:
    ready = lab.wait_ready()
    detail = lab.url if ready else lab.log_tail()
    if not report.check(ready, "JupyterLab starts on 127.0.0.1 with a token", detail):
        return
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    context.set_default_timeout(60_000)
    for path in chosen:
        page = context.new_page()
        try:
            check_notebook(page, lab, path.name, stored_notebook(path), report)
        except Exception as error:  # a control or page that did not behave: report, go on
            report.check(False, f"{path.name}: the checks ran to the end", repr(error)[:400])
        page.close()
    context.close()


# ------------------------------------------------------------------------ main
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="The course in a real browser.")
    parser.add_argument(
        "--notebooks",
        nargs="*",
        default=list(DEFAULT_NOTEBOOKS),
        help="notebook numbers to run in JupyterLab (default: 01 03 08 10)",
    )
    parser.add_argument(
        "--site",
        type=Path,
        default=ROOT / "site" / "_build" / "html",
        help="the built website (python site/build.py)",
    )
    parser.add_argument("--no-site", action="store_true", help="skip the website's pages")
    parser.add_argument("--headed", action="store_true", help="show the browser")
    parser.add_argument(
        "--require-widget-state",
        action="store_true",
        help="fail (instead of skip) a site page whose notebook stores no widget state",
    )
    args = parser.parse_args(argv)

    from playwright.sync_api import sync_playwright

    report = Report()
    notebooks = sorted(p for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    chosen = [p for p in notebooks if p.name[:2] in args.notebooks]
    workdir = Path(tempfile.mkdtemp(prefix="lexsdp-browser-"))
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    env.update(
        JUPYTER_CONFIG_DIR=str(workdir / "config"),
        JUPYTER_DATA_DIR=str(workdir / "data"),
        JUPYTER_RUNTIME_DIR=str(workdir / "runtime"),
        IPYTHONDIR=str(workdir / "ipython"),
    )
    (workdir / "notebooks").mkdir()
    for path in chosen:
        shutil.copy2(path, workdir / "notebooks")
    lab = None
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(
                executable_path=CHROMIUM, headless=not args.headed, args=["--no-sandbox"]
            )
            if chosen:
                trust_notebooks(workdir, env, report)
                lab = JupyterLab(workdir, env)
                check_notebooks_in_lab(browser, lab, chosen, report)
            if not args.no_site:
                sources = {p.stem: stored_notebook(p) for p in notebooks}
                if report.check(
                    (args.site / "index.html").is_file(),
                    "the website is built",
                    f"{args.site} (python site/build.py)",
                ):
                    try:
                        check_site(browser, args.site, sources, report, args.require_widget_state)
                    except Exception as error:  # report it and still stop everything
                        report.check(False, "site: the checks ran to the end", repr(error)[:400])
            browser.close()
    finally:
        if lab is not None:
            killed = lab.stop()
            report.check(
                lab.process.poll() is not None,
                "JupyterLab and its kernels stopped",
                f"{len(killed)} left-over process(es) killed" if killed else "",
            )
        shutil.rmtree(workdir, ignore_errors=True)
    print(f"browser check took {time.monotonic() - report.start:.0f} s")
    for line in report.failures:
        print(line)
    closing = f"{report.passed} passed, {report.failed} failed"
    print(closing + (f", {report.skipped} skipped" if report.skipped else ""))
    return 1 if report.failed else 0


if __name__ == "__main__":
    sys.exit(main())
