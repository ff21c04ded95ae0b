"""The commands a piece of shell code starts (a script, a Makefile recipe, a tmux pane): enough of bash's grammar
to find each command word behind prefixes (VAR=x, $sudo, timeout 5, env -u X), in $(...) and `...`, in case
branches and arrays used as commands, and the ROS package and node behind rosrun and roslaunch."""

import collections
import re

THIS_PACKAGE = "perception_formation"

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
            uses.extend(ros_argument_uses(args_of[0], args_of[1], args_of[2]))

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


def ros_argument_uses(command, args, where):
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
