"""The PyPI tools of the manifest (tools/dependencies.tsv, scope "pypi"), each pinned, in one venv of the workspace.

The lint stage needs ruff and `make bench` needs py-spy; neither is a Debian package at the pinned version, so
both go into .catkin_ws/tools-venv, installed on first use and reinstalled when the pin changes.
"""

import os
import subprocess
import sys

import dependency_scan

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WS = os.environ.get("PF_WS", os.path.join(REPO, ".catkin_ws"))
VENV = os.path.join(WS, "tools-venv")


def pypi_pin(name):
    """name==version of a PyPI tool, from the manifest tools/dependencies.tsv (its scope "pypi" rows)."""
    for row in dependency_scan.read_manifest():
        if row["scope"] == "pypi" and row["name"] == name:
            return row["debian12"]
    raise KeyError("tools/dependencies.tsv has no pypi row %s" % name)


def executable(name):
    """Path of the pinned tool `name` in the tools venv, installed first if it is missing or at another version."""
    pin = pypi_pin(name)
    path = os.path.join(VENV, "bin", name)
    if not os.path.exists(path) or _installed_version(name) != pin.split("==")[1]:
        if not os.path.exists(os.path.join(VENV, "bin", "pip")):
            subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
        pip = os.path.join(VENV, "bin", "pip")
        subprocess.run([pip, "install", "-q", "--disable-pip-version-check", pin], check=True)
    return path


def _installed_version(name):
    out = subprocess.run(
        [os.path.join(VENV, "bin", "pip"), "show", name], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True
    ).stdout
    for line in out.splitlines():
        if line.startswith("Version:"):
            return line.split(":", 1)[1].strip()
    return None
