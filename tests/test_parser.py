"""The grammar and the parser: every construct, every location, every error of a file."""

import time

import pytest

from sotshell.language.parser import Command, ForLoop, ProcDef, parse, parse_script

PAPER = """\
# From the paper, section III-B
loadPlugin dynamic.so
new Dynamic dyn2
dyn2.createOpPoint rleg 6
new FeatureGeneric featureCom
new FeatureGeneric featureComDes
set featureComDes.errorIN [3](0,-0,0.64)
set featureCom.sdes featureComDes
plug dyn.com featureCom.errorIN
new Task taskCom
taskCom.add featureCom
set taskCom.controlGain 1.0
sot.push taskCom
pg.parsecmd :singlesupporttime 0.780
new Selec<vector> sel
new Compose<R+T> c
new Multiply<vector,matrixHomo> m
new Inverse<matrixhomo> inv
set f.selec 000111   # rows 0..2
set m.in [2,3]((1,0,0),(0,1,0))
t.[] 0 0.25
run ../scripts/walk.sot
"""


def test_paper_snippets_parse_into_commands():
    sts = parse(PAPER, "paper.sot")
    assert all(isinstance(s, Command) for s in sts)
    assert len(sts) == 21
    heads = [s.head.text for s in sts]
    assert heads[0] == "loadPlugin" and heads[2] == "dyn2.createOpPoint"
    vec = sts[5].args[1]
    assert (vec.kind, vec.text) == ("vector", "[3](0,-0,0.64)")
    assert sts[12].args[0].text == ":singlesupporttime"
    assert [s.args[0].text for s in sts[13:17]] == ["Selec<vector>", "Compose<R+T>", "Multiply<vector,matrixHomo>",
                                                    "Inverse<matrixhomo>"]
    mat = sts[18].args[1]
    assert mat.kind == "matrix"
    assert sts[17].args[1].text == "000111" and len(sts[17].args) == 2  # the comment is gone


def test_every_command_keeps_file_line_and_column():
    sts = parse("echo a\n\n   set x.y   [2](1,2)\n", "f.sot")
    assert (sts[0].loc.filename, sts[0].loc.line, sts[0].loc.column) == ("f.sot", 1, 1)
    s = sts[1]
    assert (s.loc.line, s.loc.column) == (3, 4)
    assert (s.args[1].loc.line, s.args[1].loc.column) == (3, 14)


def test_literals_strings_flags_and_special_numbers():
    (c,) = parse('echo "two words" "with \\"quote\\"" nan -inf +inf #2:5 #!0:2 #3: ...1 [3]( 1, 2 ,3 )')
    kinds = [t.kind for t in c.args]
    assert kinds == ["string", "string", "word", "word", "word", "flags", "flags", "flags", "word", "vector"]
    assert c.args[0].text == "two words" and c.args[1].text == 'with "quote"'


def test_comments_anywhere():
    sts = parse("# top\n  # indented\necho a # trailing\n#2:5 at a line start is a comment\necho b\n")
    assert [(s.head.text, [t.text for t in s.args]) for s in sts] == [("echo", ["a"]), ("echo", ["b"])]


def test_names_with_any_characters():
    (p, c) = parse("proc demo_step1()\n-> echo x\nendproc\nresettr()\n")
    assert isinstance(p, ProcDef) and p.name.text == "demo_step1()"
    assert c.head.text == "resettr()"


def test_proc_nesting_and_parameters():
    sts = parse("proc outer a b\n-> echo a\n-> proc inner c\n-> -> echo c a\n-> endproc\n-> inner b\nendproc\n")
    (outer,) = sts
    assert outer.params == ("a", "b")
    assert isinstance(outer.body[1], ProcDef) and outer.body[1].params == ("c",)
    assert outer.body[1].body[0].head.loc.line == 4


def test_for_loop():
    (f,) = parse("for i=1:5 echo i\n")
    assert isinstance(f, ForLoop) and (f.var, f.start, f.stop) == ("i", 1, 5)


def test_keywords_are_words_after_the_first_token():
    (c,) = parse("echo proc for endproc ->")
    assert [t.text for t in c.args] == ["proc", "for", "endproc", "->"]


def test_every_syntax_error_of_a_file_is_reported():
    bad = "\n".join([
        "echo ok",
        "set a.b [3](1,2)",           # 2: size mismatch
        'echo "unterminated',          # 3
        "-> orphan",                   # 4
        "endproc",                     # 5
        "set a.b [3](1,2,",            # 6: malformed vector
        "for i=a:b echo",              # 7
        "proc p",                      # 8: never closed
        "-> echo x",
    ])
    script = parse_script(bad, "bad.sot")
    lines = [e.line for e in script.errors]
    assert lines == [2, 3, 4, 5, 6, 7, 8]
    first = script.errors[0]
    assert str(first) == "bad.sot:2:9: error: vector literal declares size 3 but has 2 entries"
    assert first.format().splitlines()[1:] == ["  set a.b [3](1,2)", "          ^"]
    assert "no 'endproc'" in script.errors[-1].message
    assert "unterminated string" in script.errors[1].message


def test_matrix_literal_checked():
    script = parse_script("set a.b [2,2]((1,0),(0,1,2))\n", "m.sot")
    assert script.errors and "row 1 has 3" in script.errors[0].message


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment", "echo a"])
def test_trivial_inputs(text):
    assert parse_script(text).errors == []


def test_parsing_speed_is_reasonable():
    text = PAPER * 50  # 1,100 lines
    parse(text)
    t0 = time.perf_counter()
    parse(text)
    rate = text.count("\n") / (time.perf_counter() - t0)
    assert rate > 2000  # the benchmark measures the real figure; this only catches a pathological slowdown


def test_two_threads_parsing_erroring_files_each_locate_their_own_errors():
    """Each parse has its own state (file name, line offset): two threads (the prompt and a CORBA servant's)
    parsing two files that end in an error, 20 times each, get every error located in their own file."""
    import threading

    from sotshell.language.parser import parse_script

    body = "".join(f"set e{i}.in [3](1,2,3)\n" for i in range(400))
    located: dict[str, list[str]] = {"a.sot": [], "b.sot": []}
    start = threading.Barrier(2)

    def work(name: str) -> None:
        start.wait()
        for _ in range(20):
            script = parse_script(body + "[3](1,2,3) oops\n", name)
            located[name] += [e.loc.filename for e in script.errors]
            located[name] += [st.loc.filename for st in script.statements[::50]]

    threads = [threading.Thread(target=work, args=(n,)) for n in located]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for name, files in located.items():
        assert len(files) == 20 * 9 and set(files) == {name}, (name, sorted(set(files)))
