# SPDX-License-Identifier: GPL-2.0-or-later
# The manual pages (make man: man/TOOL.1 from `TOOL --help=man`, lib/opt.c):
# every tool has one after the build, it is the output of its option table
# (the page the build wrote is what the tool prints now), it lists exactly
# the options of --help with exactly the description, default and range of
# --help, its SEE ALSO names every other tool, and groff renders it without
# a warning.
. "$TESTS/lib.sh"
tools=$(cd "$ROOT/tools" && ls ./*.c | sed 's|^\./||; s|\.c$||')
check "tools found ($(echo $tools))" test -n "$tools"
for t in $tools; do
    page="$ROOT/man/$t.1"
    check "$t: man/$t.1 exists after the build" test -s "$page"
    [ -s "$page" ] || continue
    "$BIN/$t" --help=man > gen.1 2> gen.err; rc=$?
    check "$t --help=man: exit 0, nothing on stderr" test "$rc" -eq 0 -a ! -s gen.err
    check "$t: man/$t.1 is what '$t --help=man' prints (generated from the option table)" cmp -s gen.1 "$page"
    "$BIN/$t" --help > help.txt
    "$BIN/$t" --help=other > help-other.txt
    check "$t --help=VALUE other than man: the help, as before" cmp -s help.txt help-other.txt
    # --help's option lines: "  --name ARG" padded to 26, a blank, the description
    "$PYTHON" - help.txt "$page" > cmp.txt <<'EOF'
import re, sys
help_lines = [l.rstrip("\n") for l in open(sys.argv[1])]
opts_help = []
for l in help_lines:
    m = re.match(r"  (--[A-Za-z0-9-]+)(\[=FILE\]| [A-Z]+)?", l)
    if not m:
        continue
    lhs = m.group(0)[2:]
    opts_help.append((m.group(1), (m.group(2) or "").strip(), l[2 + max(len(lhs), 26) + 1:]))
def unescape(s):
    for a, b in (("\\fB", ""), ("\\fR", ""), ("\\fI", ""), ("\\&", ""), ("\\:", ""), ("\\-", "-")):
        s = s.replace(a, b)
    return s.replace("\\e", "\\")
page = [l.rstrip("\n") for l in open(sys.argv[2])]
sections = [l[4:] for l in page if l.startswith(".SH ")]
i = page.index(".SH OPTIONS")
opts_page = []
while i < len(page) and page[i] != ".SH EXIT STATUS":
    if page[i] == ".TP":
        tag = re.fullmatch(r"(--[A-Za-z0-9-]+)(\[=FILE\]| [A-Z]+)?", unescape(page[i + 1]))
        desc = []
        j = i + 2
        while not page[j].startswith("."):
            desc.append(page[j]); j += 1
        opts_page.append((tag.group(1) if tag else "?" + page[i + 1], ((tag and tag.group(2)) or "").strip(),
                          unescape(" ".join(desc))))
        i = j
    else:
        i += 1
print("sections", " ".join(s.replace(" ", "_") for s in sections))
print("names_help", " ".join(o[0] for o in opts_help))
print("names_page", " ".join(o[0] for o in opts_page))
bad = [o[0] for o, p in zip(opts_help, opts_page) if o != p]
print("differ", " ".join(bad) if len(opts_help) == len(opts_page) else "count")
print("count", len(opts_help))
see = [l for l in page[page.index(".SH SEE ALSO"):] if l.startswith(".BR ")]
print("see_also", " ".join(unescape(l.split()[1]) for l in see))
codes = [page[k + 1].split()[1] for k in range(page.index(".SH EXIT STATUS"), page.index(".SH SEE ALSO"))
         if page[k] == ".TP"]
print("exit_codes", " ".join(codes))
EOF
    val() { awk -v k="$1" '$1 == k { $1 = ""; sub(/^ /, ""); print }' cmp.txt; }
    check "$t: sections NAME SYNOPSIS DESCRIPTION OPTIONS EXIT STATUS SEE ALSO ($(val sections))" \
        test "$(val sections)" = "NAME SYNOPSIS DESCRIPTION OPTIONS EXIT_STATUS SEE_ALSO"
    check "$t: the page lists every option of --help, in its order ($(val count) options)" \
        test "$(val names_help)" = "$(val names_page)" -a "$(val count)" -gt 2
    check "$t: each option's argument, description, default and range as in --help ($(val differ))" \
        test -z "$(val differ)"
    check "$t: DESCRIPTION is the purpose of --help" \
        grep -qF "$(sed -n 3p help.txt | cut -c1-60 | sed 's/-/\\-/g')" "$page"
    others=$(echo $tools | tr ' ' '\n' | grep -vx "$t" | sort | tr '\n' ' ')
    check "$t: SEE ALSO names every other tool ($(val see_also))" \
        test "$(val see_also | tr ' ' '\n' | sort | tr '\n' ' ')" = "$others"
    check "$t: EXIT STATUS 0-5 and 128+N ($(val exit_codes))" test "$(val exit_codes)" = "0 1 2 3 4 5 128+N"
    if command -v groff > /dev/null; then
        groff -ww -man -Tutf8 "$page" > rendered.txt 2> groff.err
        check "$t: groff -ww renders the page without a warning ($(head -c 200 groff.err))" \
            test ! -s groff.err -a -s rendered.txt
    else
        echo "# groff not installed: the rendering of man/$t.1 is not checked"
    fi
done
# A default shown from the library's defaults (OPT_DEST) appears identically
# in --help and in the page: load-step's --residual-tol.
d=$("$BIN/load-step" --help | awk '$1 == "--residual-tol" { match($0, /\[default [^]]*\]/); print substr($0, RSTART, RLENGTH) }')
check "load-step --help: --residual-tol has a default ($d)" test -n "$d"
check "man/load-step.1: --residual-tol's default as in --help ($d)" \
    grep -qF -- "$(echo "$d" | sed 's/-/\\-/g')" "$ROOT/man/load-step.1"
# Escaping: text never starts a line with a quote or a '.' (a request): the
# only lines that do are the page's own requests.
check "no text line starts with a quote or a '.' ($(cat "$ROOT"/man/*.1 | grep -E "^['.]" |
    grep -vE '^\.(TH|SH|TP|B|BR|PP|nh|ad)( |$)|^\.\\"' | head -3))" \
    test -z "$(cat "$ROOT"/man/*.1 | grep -E "^['.]" | grep -vE '^\.(TH|SH|TP|B|BR|PP|nh|ad)( |$)|^\.\\"')"
