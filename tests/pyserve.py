#!/usr/bin/python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""A fork server for the shell tests' python scripts (tests/lib.sh's
py_serve and py): it imports the heavy modules once (numpy, meshio,
xml.sax: ~0.3 s of CPU a start, dozens of starts per test) and runs each
script it is asked for in a process of its own, forked from it, as
`python3 SCRIPT ARG...` would: the script as __main__ with sys.argv,
the caller's working directory, standard input from a file or /dev/null,
standard output and error to files, the exit status that python gives
(sys.exit's code, 1 and a traceback for an uncaught exception).

usage: pyserve.py REQUESTS REPLIES [MODULE...]
Each request is one line of tab-separated fields: CWD STDIN STDOUT STDERR
PATH ARGV0 ARG... (PATH the script's file, ARGV0 its name: '-' for a
script the caller read from its standard input); the reply is the exit status on a line.  The server ends at
the end of REQUESTS (the test closes it), after its last child.
"""
import importlib
import os
import sys
import traceback
import types


def run_child(cwd, stdin, stdout, stderr, path, argv):
    os.chdir(cwd)
    for fd, name, flags in ((0, stdin, os.O_RDONLY), (1, stdout, os.O_WRONLY | os.O_CREAT | os.O_TRUNC),
                            (2, stderr, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)):
        f = os.open(name, flags, 0o644)
        os.dup2(f, fd)
        os.close(f)
    sys.argv = argv
    # as python sets it: the script's folder, '' for a script read from stdin
    sys.path[0] = "" if argv[0] == "-" else os.path.dirname(os.path.abspath(path))
    try:
        main_module = types.ModuleType("__main__")
        if argv[0] != "-":
            main_module.__file__ = argv[0]
        sys.modules["__main__"] = main_module
        with open(path, "rb") as f:
            code = compile(f.read(), "<stdin>" if argv[0] == "-" else argv[0], "exec")
        exec(code, main_module.__dict__)  # pylint: disable=exec-used
        rc = 0
    except SystemExit as e:  # as python's own exit: None 0, an int, else the message and 1
        if e.code is None:
            rc = 0
        elif isinstance(e.code, int):
            rc = e.code & 255
        else:
            sys.stderr.write("%s\n" % (e.code,))
            rc = 1
    except BaseException:  # pylint: disable=broad-except
        traceback.print_exc()
        rc = 1
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except OSError:
        rc = rc or 120
    os._exit(rc)


def main(argv):
    if len(argv) < 3:
        sys.stderr.write(__doc__)
        return 2
    for m in argv[3:]:
        importlib.import_module(m)
    sys.stdout.flush()
    sys.stderr.flush()
    req = open(argv[1], "r")
    rep = open(argv[2], "w")
    for line in req:
        f = line.rstrip("\n").split("\t")
        pid = os.fork()
        if pid == 0:
            req.close()
            rep.close()
            run_child(f[0], f[1], f[2], f[3], f[4], f[5:])
        _, st = os.waitpid(pid, 0)
        rc = os.waitstatus_to_exitcode(st)
        rep.write("%d\n" % (rc if rc >= 0 else 128 - rc))
        rep.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
