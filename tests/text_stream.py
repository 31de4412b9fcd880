# SPDX-License-Identifier: GPL-2.0-or-later
"""A text DEM stream read by the tests on their own (not the tools' or
paraview.py's reader): read(path) -> (header dict, {section: {column:
list}}), and check(ok, what) printing the test harness's ok / not ok line.
Import it with sys.path.insert(0, os.environ["TESTS"])."""


def read(path):
    head, sec, lines = {}, {}, open(path).read().split("\n")
    i = 1
    while lines[i] != "end_header":
        k, _, v = lines[i].partition(" ")
        head[k] = v
        i += 1
    i += 1
    while lines[i] != "end_stream":
        _, name, n = lines[i].split(" ")
        n = int(n)
        cols, types = lines[i + 1].split("\t"), lines[i + 2].split("\t")
        rows = [l.split("\t") for l in lines[i + 3:i + 3 + n]]
        sec[name] = {c: [(int if t == "i" else float)(r[j]) for r in rows] for j, (c, t) in enumerate(zip(cols, types))}
        i += 3 + n
    return head, sec


def check(ok, what):
    print(("ok - " if ok else "not ok - ") + what)
