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

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MANIFEST = os.path.join(REPO, "tools", "dependencies.tsv")
COLUMNS = ("kind", "name", "scope", "debian12", "ubuntu2004", "rosdep", "used_for")
KINDS = ("command", "module", "ros-package", "ros-node", "build")
SCOPES = ("core", "host", "field", "pypi")
THIS_PACKAGE = "perception_formation"
SCANNED_DIRS = ("tmux", "launch", "scripts", "tools", "bench", "test", "src", ".ci")

Use = collections.namedtuple("Use", "kind name where")

BUILTINS = set(
    """. : [ alias bg break builtin caller cd command compgen complete continue declare disown echo eval exit export
    false fg getopts hash jobs kill let local mapfile popd printf pushd pwd read readarray readonly return set shift
    shopt source test times trap true type ulimit umask unalias unset wait""".split()
)
KEYWORDS = set("if then else elif fi do done while until in esac function select time ! { } [[ ]]".split())
# Commands that start another command: (name, number of their own arguments to skip before it).
WRAPPERS = {"exec": 0, "nohup": 0, "setsid": 0, "sudo": 0, "nice": 0, "env": 0, "timeout": 1,
            "xvfb-run": 0, "chroot": 1, "stdbuf": 0}  # fmt: skip
WRAPPER_OPTIONS_WITH_ARGUMENT = {
    "xvfb-run": ("-s", "--server-args", "-n", "--server-num"),
    "timeout": ("-s", "-k"),
    "env": ("-u", "--unset", "-C", "--chdir"),
}
ROSLAUNCH_OPTIONS_WITH_ARGUMENT = ("-p", "--port", "--args", "--log", "-u", "--server_uri", "--run_id")
COMMAND_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.+-]*$")
ROS_PACKAGE_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
ASSIGNMENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\[[^]]*\])?\+?=")
REDIRECT = re.compile(r"^(\d*|&)(>>?|<<?<?)(&\d*)?")
SHELL_FUNCTION = re.compile(r"^\s*(?:function\s+)?([A-Za-z_][A-Za-z0-9_-]*)\s*\(\)", re.M)
ARRAY_USE = re.compile(r"^\$\{([A-Za-z_][A-Za-z0-9_]*)\[[@*]\]\}$")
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


# ---------------------------------------------------------------- shell


def _tokens(text, substitutions):
    """(kind, value, line offset) of the shell words and operators of `text`; the bodies of $(...) and `...` are
    appended to `substitutions` as (body, line offset)."""
    tokens, word, i, n = [], [], 0, len(text)

    def line():
        return text.count("\n", 0, i)

    def flush():
        if word:
            tokens.append(("word", "".join(word), line()))
            del word[:]

    def matching(start, open_char, close_char):
        depth, j = 1, start
        while j < n and depth:
            if text[j] == "\\":
                j += 1
            elif text[j] == "'" and open_char == "(":
                j = text.find("'", j + 1) if text.find("'", j + 1) >= 0 else n
            elif text[j] == open_char:
                depth += 1
            elif text[j] == close_char:
                depth -= 1
            j += 1
        return j

    while i < n:
        c = text[i]
        if text.startswith("\\\n", i):
            flush()
            i += 2
        elif c == "\\":
            word.append(text[i : i + 2])
            i += 2
        elif c == "'":
            end = text.find("'", i + 1)
            end = n if end < 0 else end
            word.append("'" + text[i + 1 : end] + "'")
            i = end + 1
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                if text[j] == "\\":
                    j += 1
                elif text.startswith("$(", j) and not text.startswith("$((", j):
                    end = matching(j + 2, "(", ")")
                    substitutions.append((text[j + 2 : end - 1], text.count("\n", 0, j)))
                    j = end - 1
                elif text[j] == "`":
                    end = text.find("`", j + 1)
                    substitutions.append((text[j + 1 : end], text.count("\n", 0, j)))
                    j = end
                j += 1
            word.append(text[i : j + 1])
            i = j + 1
        elif text.startswith("((", i) and not word:
            end = text.find("))", i)
            word.append(text[i : end + 2])
            i = end + 2
        elif text.startswith("$((", i):
            end = text.find("))", i)
            word.append(text[i : end + 2])
            i = end + 2
        elif text.startswith("$(", i):
            end = matching(i + 2, "(", ")")
            substitutions.append((text[i + 2 : end - 1], line()))
            word.append("$SUBST")
            i = end
        elif text.startswith("${", i):
            end = matching(i + 2, "{", "}")
            word.append(text[i:end])
            i = end
        elif c == "`":
            end = text.find("`", i + 1)
            end = n if end < 0 else end
            substitutions.append((text[i + 1 : end], line()))
            word.append("$SUBST")
            i = end + 1
        elif c == "#" and not word:
            end = text.find("\n", i)
            i = n if end < 0 else end
        elif c in " \t":
            flush()
            i += 1
        elif c == "\n":
            flush()
            tokens.append(("op", ";", line()))
            i += 1
        elif c in ";&|(){}" and not (c in "{}" and (word or text[i + 1 : i + 2] not in " \t\n")):
            if c == "&" and word and word[-1].endswith(">"):
                word.append(c)  # >&2
                i += 1
                continue
            flush()
            two = text[i : i + 2]
            op = two if two in (";;", "&&", "||", "|&") else c
            tokens.append(("op", op, line()))
            i += len(op)
        else:
            word.append(c)
            i += 1
    flush()
    return tokens


def _unquote(word):
    return re.sub(r"""^["']|["']$""", "", word) if len(word) > 1 and word[0] == word[-1] and word[0] in "'\"" else word


def shell_uses(text, where, functions=(), arrays=None, first_line=1):
    """Uses in shell code `text` (a script, a Makefile recipe, a tmux pane command); `where` is the file, the
    uses are reported as where:line counting from `first_line`."""
    uses, substitutions = [], []
    arrays = {} if arrays is None else arrays
    tokens = _tokens(text, substitutions)
    expect, skip, args_of, case_state, pending_array = True, 0, None, [], None

    def at(offset):
        return "%s:%d" % (where, first_line + offset)

    def close_arguments():
        if args_of is not None:
            uses.extend(_ros_argument_uses(args_of[0], args_of[1], args_of[2]))

    i = 0
    while i < len(tokens):
        kind, value, offset = tokens[i]
        i += 1
        if kind == "op":
            if pending_array is not None and value == "(":
                words = []
                while i < len(tokens) and tokens[i][:2] != ("op", ")"):
                    if tokens[i][0] == "word":
                        words.append(_unquote(tokens[i][1]))
                    i += 1
                i += 1
                if words:
                    arrays[pending_array] = words[0]
                pending_array = None
                continue
            pending_array = None
            close_arguments()
            args_of = None
            if case_state and case_state[-1] == "pattern":
                if value == ")":
                    case_state[-1] = "body"
                continue
            if case_state and value == ";;":
                case_state[-1] = "pattern"
            expect, skip = True, 0
            continue
        if case_state and case_state[-1] == "pattern":
            if value == "esac":
                case_state.pop()
            continue
        if value == "esac" and case_state and expect:
            case_state.pop()
            expect = False
            continue
        if args_of is not None:
            args_of[1].append(_unquote(value))
            continue
        if not expect:
            continue
        redirect = REDIRECT.match(value)
        if redirect and redirect.end() > 0:
            if redirect.end() == len(value):
                i += 1  # the redirection target is the next word
            continue
        if skip:
            if not value.startswith("-"):
                skip -= 1
            continue
        if value == "case":
            case_state.append("subject")
            continue
        if value == "in" and case_state and case_state[-1] == "subject":
            case_state[-1] = "pattern"
            continue
        if value in ("for", "select"):
            expect = False
            continue
        if value in KEYWORDS:
            continue
        match = ASSIGNMENT.match(value)
        if match:
            if match.end() == len(value):
                pending_array = value.split("=")[0].split("[")[0]
            continue
        name = _unquote(value)
        array = ARRAY_USE.match(name)
        if array:
            name = arrays.get(array.group(1), "")
        if re.match(r"^\$(\w+|\{\w+\})$", name):
            continue  # $sudo apt-get: a variable that may hold a command prefix or nothing
        if not name or name.startswith("$") or "$" in name.split("/")[0]:
            expect = False
            continue
        if "/" in name:
            if not name.startswith("/"):
                expect = False  # a file of this repository
                continue
            name = name.rsplit("/", 1)[1]
        if not COMMAND_NAME.match(name) or name in BUILTINS or name in functions:
            expect = False
            continue
        if name != "exec":
            uses.append(Use("command", name, at(offset)))
        if name in WRAPPERS:
            skip = WRAPPERS[name]
            options = WRAPPER_OPTIONS_WITH_ARGUMENT.get(name, ())
            while (
                i < len(tokens)
                and tokens[i][0] == "word"
                and (tokens[i][1].startswith("-") or (name == "env" and ASSIGNMENT.match(tokens[i][1])))
            ):
                i += 2 if tokens[i][1] in options else 1
            continue
        expect = False
        if name in ("rosrun", "roslaunch"):
            args_of = (name, [], at(offset))
    close_arguments()
    for body, offset in substitutions:
        uses.extend(shell_uses(body, where, functions, arrays, first_line + offset))
    return uses


def _ros_argument_uses(command, args, where):
    """The ROS package (and node) that `rosrun pkg type` or `roslaunch pkg file.launch` starts."""
    positional, skip_next = [], False
    for arg in args:
        if skip_next:
            skip_next = False
        elif arg is None or ":=" in arg:
            positional.append(None)
        elif arg.startswith("-"):
            skip_next = command == "roslaunch" and arg in ROSLAUNCH_OPTIONS_WITH_ARGUMENT
        else:
            positional.append(arg)
    if not positional or positional[0] is None or not ROS_PACKAGE_NAME.match(positional[0]):
        return []
    package = positional[0]
    if package == THIS_PACKAGE:
        return []
    uses = [Use("ros-package", package, where)]
    if command == "rosrun" and len(positional) > 1 and positional[1]:
        uses.append(Use("ros-node", "%s/%s" % (package, positional[1]), where))
    return uses


def shell_functions(texts):
    return {name for text in texts for name in SHELL_FUNCTION.findall(text)}


def makefile_recipes(text):
    """(line number, command) of every recipe line, with the Makefile's simple variables substituted."""
    variables = dict(re.findall(r"^([A-Za-z_][A-Za-z0-9_]*)\s*[:?]?=\s*(.*)$", text, re.M))
    recipes = []
    for number, line in enumerate(text.splitlines(), 1):
        if line.startswith("\t"):
            command = line.lstrip("\t").lstrip("@-+")
            for _ in range(5):  # variables that name variables
                command = re.sub(r"\$\(([A-Za-z_]+)\)", lambda m: variables.get(m.group(1), "$" + m.group(1)), command)
            recipes.append((number, command.replace("$$", "$")))
    return recipes


def tmux_session_commands(text):
    """(line number, shell command) of a tmuxinator session.yml: panes, pre_window and the like, and the Ruby
    back-quoted commands; each ERB expression is replaced by each string literal it can produce."""
    commands = []
    for block in re.finditer(r"<%(?!=)(.*?)%>", text, re.S):
        number = text.count("\n", 0, block.start()) + 1
        commands += [(number, cmd) for cmd in re.findall(r"`([^`]*)`", block.group(1))]
    body = re.sub(r"<%(?!=).*?%>", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    keys = r"(?:pre_window|pre|post|tmux_command|on_project_\w+)"
    for number, line in enumerate(body.splitlines(), 1):
        match = re.match(r"^\s*(?:- |%s:\s)(.*)$" % keys, line)
        if not match or match.group(1).rstrip().endswith(":"):
            continue
        variants = [match.group(1)]
        for erb in re.findall(r"<%=.*?%>", match.group(1)):
            literals = re.findall(r'"([^"]*)"', erb) or [""]
            variants = [v.replace(erb, lit, 1) for v in variants for lit in literals]
        commands += [(number, v) for v in variants]
    return commands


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
                    uses += _ros_argument_uses(command, words[1:], where)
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
