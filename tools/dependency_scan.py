#!/usr/bin/python3
"""Every command, ROS package, ROS node and Python module that this repository starts or imports, found by reading
the Makefile, tmux sessions, launch files, scripts, tools, benches, tests and sources, and the manifest
(tools/dependencies.tsv) that says which Debian 12 / Ubuntu 20.04 package provides each.

A use that the manifest lacks is a missing install step on a fresh machine: test/unit/test_dependency_manifest.py
fails on it. Run this file to list what it finds and what the manifest lacks.
"""

import ast
import collections
import os
import re
import sys
import sysconfig
import xml.etree.ElementTree as ElementTree

from shell_commands import (
    THIS_PACKAGE,
    Use,
    makefile_recipes,
    ros_argument_uses,
    shell_functions,
    shell_uses,
    tmux_session_commands,
)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MANIFEST = os.path.join(REPO, "tools", "dependencies.tsv")
COLUMNS = ("kind", "name", "scope", "debian12", "ubuntu2004", "rosdep", "used_for")
KINDS = ("command", "module", "ros-package", "ros-node", "build")
SCOPES = ("core", "host", "field", "pypi")
SCANNED_DIRS = ("tmux", "launch", "scripts", "tools", "bench", "test", "src", ".ci")

SUBPROCESS_CALLS = ("run", "Popen", "call", "check_call", "check_output")
# Functions of this repository that start their first argument, such as tools/run_tests.py's run(cmd).
RUNNER_NAME = re.compile(r"^_?(run|call|popen|spawn|launch|execute)(_|$)", re.I)


def read_manifest(path=MANIFEST):
    """Rows of the manifest as dicts; '#' lines are comments. Raises ValueError naming a malformed line."""
    rows = []
    with open(path) as handle:
        for number, line in enumerate(handle, 1):
            if not line.strip() or line.startswith("#"):
                continue
            cells = line.rstrip("\n").split("\t")
            if len(cells) != len(COLUMNS):
                raise ValueError(
                    "%s:%d: %d tab-separated cells, expected %d" % (path, number, len(cells), len(COLUMNS))
                )
            row = dict(zip(COLUMNS, cells))
            row["line"] = number
            rows.append(row)
    return rows


# ---------------------------------------------------------------- python


def _is_subprocess_call(node):
    func = node.func
    if isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name):
        if func.value.id == "subprocess" and func.attr in SUBPROCESS_CALLS:
            return "subprocess"
        if func.value.id == "shutil" and func.attr == "which":
            return "which"
        if func.value.id == "os" and func.attr in ("system", "popen"):
            return "shell"
    if isinstance(func, ast.Name) and RUNNER_NAME.match(func.id):
        return "subprocess"
    return None


def _strings(node, assigned, depth=0):
    """The command word lists `node` can stand for: [str or None, ...] per alternative."""
    if depth > 5:
        return []
    if isinstance(node, (ast.List, ast.Tuple)):
        prefix = []
        for elt in node.elts:
            if isinstance(elt, ast.Constant) and isinstance(elt.value, str):
                prefix.append(elt.value)
            elif isinstance(elt, ast.BinOp) and isinstance(elt.op, ast.Mod) and isinstance(elt.left, ast.Constant):
                prefix.append(elt.left.value)
            elif isinstance(elt, ast.Name) and not prefix:
                values = [v for value in assigned.get(elt.id, ()) for v in _strings(value, assigned, depth + 1)]
                if not values:
                    return [[None]]
                return [v + [None] * (len(node.elts) - 1) for v in values]
            else:
                prefix.append(None)
        return [prefix]
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        return _strings(node.left, assigned, depth + 1)
    if isinstance(node, ast.Name):
        return [v for value in assigned.get(node.id, ()) for v in _strings(value, assigned, depth + 1)]
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [[node.value]]
    return []


def python_uses(source, where_prefix, functions=()):
    tree = ast.parse(source)
    assigned = collections.defaultdict(list)
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign):
            for target in node.targets:
                if isinstance(target, ast.Name):
                    assigned[target.id].append(node.value)
    uses = []
    for node in ast.walk(tree):
        where = "%s:%d" % (where_prefix, getattr(node, "lineno", 0))
        if isinstance(node, ast.Import):
            uses += [Use("module", alias.name.split(".")[0], where) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and not node.level:
            uses.append(Use("module", node.module.split(".")[0], where))
        elif isinstance(node, ast.Call) and node.args:
            call = _is_subprocess_call(node)
            func = node.func
            if isinstance(func, ast.Attribute) and func.attr == "import_module":
                if isinstance(node.args[0], ast.Constant):
                    uses.append(Use("module", node.args[0].value.split(".")[0], where))
            if call is None:
                continue
            for words in _strings(node.args[0], assigned):
                if not words or words[0] is None:
                    continue
                first = words[0]
                if call == "shell" or (call == "subprocess" and len(words) == 1 and " " in first):
                    uses += shell_uses(first, where_prefix, functions, first_line=node.lineno)
                    continue
                if "/" in first and not first.startswith("/"):
                    continue  # a file of this repository
                command = first.rsplit("/", 1)[-1]
                uses.append(Use("command", command, where))
                if command in ("bash", "sh") and len(words) > 2 and words[1] == "-c" and words[2]:
                    uses += shell_uses(words[2], where_prefix, functions, first_line=node.lineno)
                if command in ("rosrun", "roslaunch"):
                    uses += ros_argument_uses(command, words[1:], where)
    return uses


# ---------------------------------------------------------------- launch files


def launch_uses(text, where_prefix):
    uses = []
    root = ElementTree.fromstring(text)
    for element in root.iter():
        where = "%s <%s name=%s>" % (where_prefix, element.tag, element.get("name", element.get("test-name", "")))
        if element.tag in ("node", "test") and element.get("pkg") not in (None, THIS_PACKAGE):
            uses.append(Use("ros-package", element.get("pkg"), where))
            uses.append(Use("ros-node", "%s/%s" % (element.get("pkg"), element.get("type")), where))
        if element.get("launch-prefix"):
            uses += shell_uses(element.get("launch-prefix"), where)
        for value in element.attrib.values():
            uses += [
                Use("ros-package", p, where) for p in re.findall(r"\$\(find ([^)\s]+)\)", value) if p != THIS_PACKAGE
            ]
    return uses


# ---------------------------------------------------------------- the repository


def _files(repo):
    for top in SCANNED_DIRS:
        for root, dirs, files in os.walk(os.path.join(repo, top)):
            dirs[:] = sorted(d for d in dirs if not d.startswith((".catkin_ws", ".venv", "__pycache__")))
            for name in sorted(files):
                yield os.path.join(root, name)
    yield os.path.join(repo, "Makefile")


def _kind_of(path):
    name = os.path.basename(path)
    if name == "Makefile":
        return "make"
    if name == "session.yml":
        return "tmux"
    if name.endswith((".launch", ".test")):
        return "launch"
    if name.endswith(".py"):
        return "python"
    if name.endswith(".sh"):
        return "shell"
    try:
        with open(path) as handle:
            first = handle.readline()
    except (OSError, UnicodeDecodeError):
        return None
    if first.startswith("#!") and "python" in first:
        return "python"
    if first.startswith("#!") and re.search(r"\b(ba)?sh\b", first):
        return "shell"
    return None


def local_modules(repo):
    """Top-level Python names this repository provides itself (packages under src/, test helper modules)."""
    names = set()
    for path in _files(repo):
        if path.endswith(".py"):
            names.add(os.path.basename(path)[:-3])
    for entry in os.listdir(os.path.join(repo, "src")):
        if os.path.isdir(os.path.join(repo, "src", entry)):
            names.add(entry)
    return names


def stdlib_modules():
    names = set(sys.builtin_module_names)
    if hasattr(sys, "stdlib_module_names"):
        return names | set(sys.stdlib_module_names)
    paths = sysconfig.get_paths()
    for directory in (paths["stdlib"], os.path.join(paths["stdlib"], "lib-dynload")):
        for entry in os.listdir(directory):
            names.add(re.sub(r"(\.cpython.*)?\.(py|so)$", "", entry))
    return names


def scan(repo=REPO):
    """Every use in the repository, with where it is (path:line)."""
    files = [(path, _kind_of(path)) for path in _files(repo)]
    files = [(path, kind) for path, kind in files if kind]
    texts = {}
    for path, _ in files:
        with open(path) as handle:
            texts[path] = handle.read()
    functions = shell_functions(texts[p] for p, k in files if k in ("shell", "tmux"))
    uses = []
    for path, kind in files:
        rel, text = os.path.relpath(path, repo), texts[path]
        if kind == "make":
            for number, command in makefile_recipes(text):
                uses += shell_uses(command, rel, functions, first_line=number)
        elif kind == "tmux":
            for number, command in tmux_session_commands(text):
                uses += shell_uses(command, rel, functions, first_line=number)
        elif kind == "shell":
            uses += shell_uses(text, rel, functions)
        elif kind == "python":
            uses += python_uses(text, rel, functions)
        elif kind == "launch":
            uses += launch_uses(text, rel)
    exclude = local_modules(repo) | stdlib_modules() | {"__future__"}
    return [u for u in uses if not (u.kind == "module" and u.name in exclude)]


def missing(uses, rows):
    """Uses whose (kind, name) no manifest row names."""
    listed = {(row["kind"], row["name"]) for row in rows}
    return [u for u in uses if (u.kind, u.name) not in listed]


def main():
    rows = read_manifest()
    uses = scan()
    by_name = collections.defaultdict(list)
    for use in uses:
        by_name[(use.kind, use.name)].append(use.where)
    lacking = {(u.kind, u.name) for u in missing(uses, rows)}
    for (kind, name), wheres in sorted(by_name.items()):
        flag = "MISSING" if (kind, name) in lacking else "ok"
        print(
            "%-8s %-12s %-34s %s%s" % (flag, kind, name, wheres[0], " (+%d)" % (len(wheres) - 1) if wheres[1:] else "")
        )
    return 1 if lacking else 0


if __name__ == "__main__":
    sys.exit(main())
