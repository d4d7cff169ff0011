"""The Rerun viewer inline in JupyterLab, offline: a real client, end to end.

JupyterLab from the project's environment, started headless on 127.0.0.1; a notebook that simulates a jump
and calls :func:`biped.reports.recording.show`, opened in headless Chromium with every outside host
unreachable; its cells run; the viewer's canvas draws the robot (each link's colour found on the screen, as
the web-viewer test of tests/test_recording.py finds them).
"""

import json
import os
import re
import secrets
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from biped.reports.recording import LINK_COLORS
from browser import chromium, keep_artifact, open_page, stop_group

LAB = Path(sys.executable).with_name("jupyter-lab")

#: The notebook: a jump and the inline viewer (the first cell's output, near the top of the page).
CELLS = [
    "from biped.engine.jump import simulate\n"
    "from biped.model.parameters import Parameters\n"
    "from biped.reports.recording import show\n"
    "show(simulate(Parameters.configuration('config1')), 'config1', width=900, height=560)",
]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def link_counts(png: Path) -> dict[str, int]:
    """Pixels of each link's colour on the screen."""
    from PIL import Image

    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    return {link: int((np.abs(image - np.array(color)).max(axis=2) <= 10).sum()) for link, color in LINK_COLORS.items()}


def wait_for_server(url: str, process: subprocess.Popen, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert process.poll() is None, f"jupyter-lab exited with status {process.returncode}"
        try:
            with urllib.request.urlopen(url, timeout=5) as reply:
                if reply.status == 200:
                    return
        except OSError:
            time.sleep(0.5)
    raise TimeoutError(f"JupyterLab did not answer {url} within {timeout} s")


def wait_for_idle_kernel(base: str, token: str, process: subprocess.Popen, timeout: float) -> None:
    """The notebook's kernel started and idle (the server's REST API)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert process.poll() is None, f"jupyter-lab exited with status {process.returncode}"
        with urllib.request.urlopen(f"{base}/api/kernels?token={token}", timeout=10) as reply:
            if any(k.get("execution_state") == "idle" for k in json.load(reply)):
                return
        time.sleep(1)
    raise TimeoutError(f"no idle kernel within {timeout} s")


#: Fewest pixels of each link's colour that make a drawn link (the foot is short and thin).
DRAWN = {"foot": 20, "shank": 50, "thigh": 50, "torso": 50}


@pytest.mark.skipif(chromium() is None, reason="Debian's chromium is not installed (.ci/run installs it)")
@pytest.mark.skipif(not LAB.exists(), reason="jupyter-lab is not in this environment")
def test_jupyterlab_shows_the_viewer_inline_offline_and_it_draws_the_robot(tmp_path):
    root = tmp_path / "lab"
    root.mkdir()
    notebook = {"cells": [{"cell_type": "code", "execution_count": None, "id": f"c{i}", "metadata": {},
                           "outputs": [], "source": source} for i, source in enumerate(CELLS)],
                "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}},
                "nbformat": 4, "nbformat_minor": 5}
    (root / "viewer.ipynb").write_text(json.dumps(notebook))
    port, token = free_port(), secrets.token_hex(16)
    home = tmp_path / "home"
    env = {**os.environ, "JUPYTER_CONFIG_DIR": str(home / "config"), "JUPYTER_DATA_DIR": str(home / "data"),
           "JUPYTER_RUNTIME_DIR": str(home / "runtime"), "JUPYTERLAB_SETTINGS_DIR": str(home / "settings"),
           "JUPYTERLAB_WORKSPACES_DIR": str(home / "workspaces"), "IPYTHONDIR": str(home / "ipython")}
    env.pop("RERUN_NOTEBOOK_ASSET", None)  # show's own default: the package's files, from this machine
    command = [str(LAB), "--no-browser", "--ServerApp.ip=127.0.0.1", f"--ServerApp.port={port}",
               "--ServerApp.port_retries=0", f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root}",
               "--LabApp.expose_app_in_browser=True", "--LabApp.news_url=None",
               "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"]
    if os.geteuid() == 0:
        command.append("--allow-root")
    with open(tmp_path / "lab.log", "wb") as log:
        # jupyter-lab itself, in a session of its own: stopping its group stops the server and its kernels
        server = subprocess.Popen(command, env=env, cwd=root, stdin=subprocess.DEVNULL, stdout=log,
                                  stderr=subprocess.STDOUT, start_new_session=True)
    shot = tmp_path / "lab.png"
    try:
        base = f"http://127.0.0.1:{port}"
        wait_for_server(f"{base}/api/status?token={token}", server, 120)
        with open_page(f"{base}/lab/tree/viewer.ipynb?token={token}", offline=True, width=1280, height=1000,
                       timeout=60, log=tmp_path / "chromium.log") as page:
            page.wait_for("window.jupyterapp !== undefined && document.querySelector('.jp-Notebook .jp-Cell') !== null",
                          timeout=120, interval=1)
            wait_for_idle_kernel(base, token, server, 180)
            page.screenshot(shot)
            before = link_counts(shot)
            page.evaluate("jupyterapp.commands.execute('notebook:run-all-cells')")
            page.wait_for("document.querySelector('.jp-OutputArea-output canvas') !== null", timeout=240, interval=1)
            deadline = time.monotonic() + 240
            while True:
                time.sleep(3)
                page.screenshot(shot)
                counts = link_counts(shot)
                if all(counts[k] >= n for k, n in DRAWN.items()) or time.monotonic() > deadline:
                    break
            errors = page.evaluate("Array.from(document.querySelectorAll('.jp-OutputArea-output[data-mime-type="
                                   "\"application/vnd.jupyter.stderr\"], .jp-RenderedText[data-mime-type="
                                   "\"application/vnd.jupyter.error\"]')).map(e => e.innerText).join('\\n')")
            outside = page.evaluate("performance.getEntriesByType('resource').map(r => r.name)"
                                    ".filter(u => !/^https?:\\/\\/(127\\.0\\.0\\.1|localhost)[:/]/.test(u))")
    finally:
        stop_group(server, grace=20)
    keep_artifact(shot, tmp_path, "lab.png")
    assert all(before[k] < n for k, n in DRAWN.items()), f"link colours before the cells ran: {before}"
    assert all(counts[k] >= n for k, n in DRAWN.items()), f"link colours on the screen: {counts}; errors: {errors}; see {shot}"
    # the viewer asks api.github.com for Rerun's latest release (an update notice), which fails offline and
    # changes nothing; what it needs to run, its code and styles, must all come from this machine
    needed = [u for u in outside if re.search(r"\.(js|mjs|wasm|css|woff2?)(\?|$)", u)]
    assert needed == [], f"loaded from another host: {needed}"
