"""Compiles every given file with the running interpreter (Python 3.8): a 3.9+ construct fails here."""

import sys

failed = 0
for path in sys.argv[1:]:
    try:
        with open(path, "rb") as handle:
            compile(handle.read(), path, "exec", dont_inherit=True)
    except SyntaxError as err:
        failed += 1
        print("%s:%s: %s" % (path, err.lineno, err.msg))
print("%d files, %d with Python 3.8 syntax errors" % (len(sys.argv) - 1, failed))
sys.exit(1 if failed else 0)
