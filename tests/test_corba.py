"""The CORBA server (paper II-C) on real omniORB, loopback only: a server process ticking a kinematic Talos,
clients from sotshell.remote, from the IDL file alone, and `sotshell --connect`."""

import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"


def _sotshell(*args, env, **kw):
    return subprocess.Popen([sys.executable, "-m", "sotshell.shell.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=ROOT, env=env, **kw)


def _wait_uri(proc, timeout=60.0):
    """The URI a server prints (`serving at corbaloc::...`), read from its stdout."""
    deadline = time.monotonic() + timeout
    seen = []
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            if proc.poll() is not None:
                raise AssertionError(f"the server exited: {''.join(seen)} {proc.stderr.read()}")
            continue
        seen.append(line)
        m = re.search(r"^serving at (corbaloc::\S+)", line)
        if m:
            return m.group(1)
    raise AssertionError(f"no URI within {timeout} s: {''.join(seen)}")


def _stop(proc):
    proc.send_signal(signal.SIGTERM)
    try:
        return proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    cache = tmp_path_factory.mktemp("cache")
    old = os.environ.get("XDG_CACHE_HOME")
    os.environ["XDG_CACHE_HOME"] = str(cache)  # the stubs are generated afresh, in this process and the servers
    yield dict(os.environ, PYTHONUNBUFFERED="1")
    if old is None:
        os.environ.pop("XDG_CACHE_HOME", None)
    else:
        os.environ["XDG_CACHE_HOME"] = old


@pytest.fixture(scope="module")
def server(env, tmp_path_factory):
    ior = tmp_path_factory.mktemp("srv") / "sot.ior"
    proc = _sotshell(str(DATA / "corba_server.sot"), "--serve", "--ior-file", str(ior), env=env)
    uri = _wait_uri(proc)
    yield {"uri": uri, "ior": ior, "proc": proc}
    rc = _stop(proc)
    assert rc == 0, proc.stderr.read()  # SIGTERM ends --serve cleanly


@pytest.fixture(scope="module")
def client(server):
    from sotshell.remote import connect

    c = connect(server["uri"], timeout=10)
    yield c
    c.close()


def _ticks(client):
    return int(re.search(r"time = (\d+)", client.run_and_read("OpenHRP.print")).group(1))


def test_the_uri_and_the_ior_file_both_reach_the_server(server, client):
    from sotshell.remote import connect

    assert re.fullmatch(r"corbaloc::127\.0\.0\.1:\d+/sot", server["uri"])
    assert server["ior"].read_text().startswith("IOR:")
    with connect("file:" + str(server["ior"]), timeout=5) as c2:
        assert c2.run_and_read("v3.out") == "[3](1,2,3)"
    assert "coshell: serving at" in client.run_and_read("coshell.ping")


def test_a_client_generated_from_the_idl_alone(server, tmp_path, env):
    from sotshell.remote.orb import prefix

    stubs = tmp_path / "stubs"
    stubs.mkdir()
    subprocess.run([sys.executable, str(prefix() / "bin" / "omniidl"), "-bpython", "-C", str(stubs),
                    str(ROOT / "idl" / "sot-server.idl")], check=True, timeout=60)
    r = subprocess.run([sys.executable, str(DATA / "idl_client.py"), str(stubs), server["uri"]],
                       capture_output=True, text=True, timeout=60, env=env)
    assert r.returncode == 0, r.stderr
    out = dict(line.split(": ", 1) for line in r.stdout.splitlines())
    assert out["narrowed"] == "True"
    assert "taskLh" in out["stack"] and "taskPosture" in out["stack"]
    lh = np.array(eval(out["lh"]))
    assert lh.shape == (16,) and lh[15] == 1.0 and lh[11] > 0.5  # a homogeneous matrix, the hand above 0.5 m
    assert len(eval(out["error"])) == 3
    assert out["bad"].startswith("<remote>:1:") and "nobody" in out["bad"]
    assert eval(out["target"]) == [0.1, 0.2, 0.3]
    assert "rank 99" in out["signal error"]
    assert int(out["client"]) >= 1


def test_remote_signals_both_ways(client):
    from sotshell.remote import RemoteError

    out = client.create_output_vector_signal("offset")
    assert client.create_output_vector_signal("offset") == out  # a client that reconnects gets its rank back
    client.write_output_vector_signal(out, [1.0, 2.0, 3.0])
    client.run("new Add<vector> shifted\nplug coshell.offset shifted.in1\nplug v3.out shifted.in2")
    rank = client.create_input_vector_signal("measured")
    client.run("plug shifted.out coshell.measured")
    client.read_seq_input_vector_signal(rank)  # from now on
    time.sleep(0.2)
    rec = client.read_input_vector_signal(rank)
    assert rec.shape == (4,) and list(rec[1:]) == [2.0, 4.0, 6.0]
    client.write_output_vector_signal(out, [0.0, 0.0, -3.0])
    time.sleep(0.2)
    seq = client.read_seq_input_vector_signal(rank)
    assert seq.shape[1] == 4 and len(seq) >= 10
    stamps = seq[:, 0]
    assert np.all(np.diff(stamps) > 0) and np.allclose(np.diff(stamps), 0.005)  # every tick, in time order
    assert list(seq[-1, 1:]) == [1.0, 2.0, 0.0]
    assert {tuple(r[1:]) for r in seq} <= {(2.0, 4.0, 6.0), (1.0, 2.0, 0.0)}
    with pytest.raises(RemoteError, match="has size 3; got 2"):
        client.write_output_vector_signal(out, [1.0, 2.0])
    with pytest.raises(RemoteError, match="rank 99"):  # (no such rank: the 2010 signals and offset are 0..7)
        client.write_output_vector_signal(99, [1.0])
    np.testing.assert_array_equal(client.value("shifted.out"), [1.0, 2.0, 0.0])
    assert client.value("dyn.com").shape == (3,)
    assert client.value("taskPosture.controlGain") == 1.0
    assert client.value("OpenHRP.state").shape == (38,)
    t0 = _ticks(client)
    time.sleep(0.1)
    assert _ticks(client) > t0  # the loop kept ticking through all of it


@pytest.mark.parametrize("line", ["run /etc/passwd", "import foo", "loadPlugin tests/data/myplugin.py",
                                  "writegraph /tmp/x.dot", "new Tracer tr\ntr.open /tmp pre .dat",
                                  'OpenHRP.periodicCall addCmd "run x.sot"', "try run x.sot",
                                  "proc evil\n-> run x.sot\nendproc\nevil"])
def test_code_and_files_are_refused_remotely(client, line):
    answer = client.run_and_read(line)
    assert "refused:" in answer and "--allow-code" in answer and re.search(r"<remote>:\d+:\d+: error:", answer)


def test_everything_else_is_allowed_and_errors_are_located(client):
    assert client.run_and_read("new VectorConstant w\nw.set [2](5,6)\nw.out") == "[2](5,6)"
    answer = client.run_and_read("echo before\nplug w.out nobody.in")
    assert answer.startswith("before\n<remote>:2:12: error:") and "  plug w.out nobody.in" in answer
    assert client.run_and_read("w.set [3](1,2)").startswith("<remote>:1:7: error: vector literal")  # syntax
    assert client.run_and_read("dyn.createOpPoint x no_such_frame").startswith("<remote>:1:1: error:")  # raises
    assert client.complete("v3.o") == ["v3.out"]
    assert "OpenHRP." in client.complete("Open")
    assert client.complete("run ") == [] and client.complete("writegraph /") == []  # no listing of server files


def test_size_limits_and_malformed_text(client):
    from sotshell.remote import RemoteError

    with pytest.raises(RemoteError, match="limit"):
        client.run_and_read("echo " + "x" * (10 << 20))  # 10 MB
    with pytest.raises(RemoteError, match="limit"):
        client.run("#" * ((1 << 20) + 1))
    r = client.create_output_vector_signal("big")
    with pytest.raises(RemoteError, match="limit"):
        client.write_output_vector_signal(r, np.zeros(1_000_001))
    client.write_output_vector_signal(r, np.zeros(1_000_000))  # at the limit: accepted
    answer = client._server.runAndRead("echo \xff\xfe")  # raw bytes that are not UTF-8
    assert "not valid UTF-8" in answer
    assert client.run_and_read("echo héllo €") == "héllo €"


def test_connect_with_lines_and_files(server, env, tmp_path):
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--connect", server["uri"], "-c", "v3.out",
                        "-c", "bogus 1", "-c", "echo never"], capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 1
    assert r.stdout.splitlines() == ["[3](1,2,3)"]
    assert "<-c 2>:1:1: error: unknown command 'bogus'" in r.stderr and "Traceback" not in r.stderr
    f = tmp_path / "remote.sot"
    f.write_text("echo one\nproc twice x\n-> echo x\n-> echo x\nendproc\ntwice hi\n\nv3.nothing\necho no\n")
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--connect", server["uri"], str(f)],
                       capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 1
    assert r.stdout.splitlines() == ["one", "hi", "hi"]
    assert f"{f}:8:1: error: entity 'v3'" in r.stderr and "  v3.nothing" in r.stderr
    f.write_text("echo fine\nset a.b [3](1,2)\n")
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--connect", server["uri"], str(f)],
                       capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 1 and r.stdout == "" and f"{f}:2:9: error:" in r.stderr  # parsed before sending


def test_faults_leave_the_server_serving_and_the_loop_ticking(server, client, env):
    # a client killed in the middle of a call
    code = (f"from sotshell.remote import connect; c = connect({server['uri']!r}); "
            "c.run_and_read('sleep 3')")
    victim = subprocess.Popen([sys.executable, "-c", code], env=env)
    time.sleep(1.5)
    victim.kill()
    victim.wait()
    # a client that connects, sends half a request and never reads
    host, port = re.match(r"corbaloc::(.+):(\d+)/sot", server["uri"]).groups()
    s = socket.create_connection((host, int(port)), timeout=5)
    s.sendall(b"GIOP\x01\x02\x01\x00\x00\x10\x00\x00garbage")
    t0 = _ticks(client)
    assert client.run_and_read("v3.out") == "[3](1,2,3)"
    assert "error" in client.run_and_read("sot.push nobody")
    time.sleep(0.1)
    assert _ticks(client) > t0
    s.close()


def test_server_restarted_while_a_client_is_connected(env):
    from sotshell.remote import RemoteError, connect
    from sotshell.remote.orb import free_port

    port = free_port("127.0.0.1")
    args = ["-c", "new VectorConstant v", "-c", "v.set [1](7)", "--serve", "--allow-code",
            "--endpoint", f"127.0.0.1:{port}"]
    proc = _sotshell(*args, env=env)
    uri = _wait_uri(proc)
    c = connect(uri, timeout=3)
    assert c.run_and_read("v.out") == "[1](7)"
    assert "not found" in c.run_and_read("run no/such/file.sot")  # allowed here: a located error
    proc.kill()
    proc.wait()
    t0 = time.monotonic()
    with pytest.raises(RemoteError, match="not running or went away|no answer"):
        c.read_vector("v.out")
    assert time.monotonic() - t0 < 5
    proc = _sotshell(*args, env=env)
    try:
        _wait_uri(proc)
        np.testing.assert_array_equal(c.read_vector("v.out"), [7.0])  # the same client, the new server
    finally:
        assert _stop(proc) == 0


def test_naming_service(env, tmp_path):
    from sotshell.remote import connect
    from sotshell.remote.orb import free_port, prefix

    port = free_port("127.0.0.1")
    names = subprocess.Popen([str(prefix() / "bin" / "omniNames"), "-start", str(port), "-datadir", str(tmp_path),
                              "-ORBendPoint", f"giop:tcp:127.0.0.1:{port}"],
                             env=dict(env, LD_LIBRARY_PATH=str(prefix() / "lib")),
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ns = f"corbaloc::127.0.0.1:{port}/NameService"
    proc = None
    try:
        time.sleep(1.0)
        proc = _sotshell("-c", "new VectorConstant v", "-c", "v.set [2](1,2)", "--serve", "--naming", ns, env=env)
        _wait_uri(proc)
        with connect("corba", naming=ns, timeout=5) as c:
            assert c.run_and_read("v.out") == "[2](1,2)"
        with connect(f"corbaname::127.0.0.1:{port}#sot", timeout=5) as c:
            assert c.run_and_read("v.out") == "[2](1,2)"
        r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--connect", "corba", "--naming", ns,
                            "-c", "v.out"], capture_output=True, text=True, env=env, timeout=60)
        assert r.returncode == 0 and r.stdout.strip() == "[2](1,2)", r.stderr
    finally:
        if proc is not None:
            _stop(proc)
        names.kill()
        names.wait()


def test_connect_to_nothing_is_a_message_not_a_hang(env):
    from sotshell.remote.orb import free_port

    port = free_port("127.0.0.1")
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--connect", f"corbaloc::127.0.0.1:{port}/sot",
                        "--timeout", "2", "-c", "echo x"], capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 1 and "cannot connect" in r.stderr and "not running" in r.stderr
    assert time.monotonic() - t0 < 15


def test_serve_with_the_prompt_and_the_server_entity(env):
    proc = _sotshell("-c", "new VectorConstant v", "-c", "v.set [1](4)", "--serve", "-i", env=env,
                     stdin=subprocess.PIPE)
    uri = _wait_uri(proc)
    from sotshell.remote import connect

    with connect(uri, timeout=5) as c:
        cid = c.register_client()
        assert f"client {cid}: registered" in c.run_and_read("corba.clients")
        assert c.run_and_read(f"corba.ping {cid}") == f"client {cid}: registered"
        rank = c.create_input_vector_signal("seen")
        c.run("plug v.out corba.seen\ncorba.buffer seen 5")
        np.testing.assert_array_equal(c.read_input_vector_signal(rank), [0.0, 4.0])  # no tick yet: the value now
        assert "no remote input signal 'nope'" in c.run_and_read("corba.buffer nope 5")
        c.unregister_client()
        assert "0 registered clients" in c.run_and_read("corba.clients")
    out, err = proc.communicate("v.out\n", timeout=30)  # the prompt reads the pipe, then leaves at its end
    assert proc.returncode == 0, err
    assert "[1](4)" in out


def test_endpoints_and_the_policy():
    from sotshell.remote.policy import refusal
    from sotshell.remote.server import is_loopback, parse_endpoint
    from sotshell import Interpreter
    from sotshell.language.parser import parse_script

    assert parse_endpoint(None) == ("127.0.0.1", 0)
    assert parse_endpoint("localhost:2809") == ("localhost", 2809)
    assert parse_endpoint("[::1]:9000") == ("::1", 9000)
    with pytest.raises(ValueError, match="HOST:PORT"):
        parse_endpoint("host:port")
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("::1")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.10")
    it = Interpreter()
    it.execute("new Tracer tr\nnew VectorConstant v")

    def why(line):
        return refusal(it, parse_script(line, "t").statements[0])

    for line in ("run a.sot", "import a", "loadPlugins list", "writegraph g.dot", "tr.open /tmp", "tr.plot a.png",
                 "pushImportPaths /tmp"):
        assert why(line), line
    for line in ("new Task t", "plug v.out tr.nothing", "tr.add v.out", "tr.start", "v.set [1](1)", "help"):
        assert why(line) is None, line


def test_a_server_that_never_answers_is_a_timeout(env):
    from sotshell.remote import RemoteError, connect

    with socket.socket() as mute:  # accepts connections (the backlog) and never answers
        mute.bind(("127.0.0.1", 0))
        mute.listen(4)
        port = mute.getsockname()[1]
        t0 = time.monotonic()
        with pytest.raises(RemoteError, match="no answer within 1 s"):
            connect(f"corbaloc::127.0.0.1:{port}/sot", timeout=1)
        assert time.monotonic() - t0 < 5


def test_server_command_in_this_process(env):
    from sotshell import Interpreter
    from sotshell.remote import CommandFailed, connect

    it = Interpreter(sink=lambda text: None)
    out = it.execute("new ServerCommand srv\nsrv.start\nnew VectorConstant v\nv.set [2](3,4)")
    uri = re.search(r"serving at (\S+)", out).group(1)
    try:
        assert it.execute("srv.start").startswith("srv: already serving")
        with connect(uri, timeout=5) as c:
            np.testing.assert_array_equal(c.value("v.out"), [3.0, 4.0])
            with pytest.raises(CommandFailed, match=r"<remote>:1:1: error: entity 'w' does not exist"):
                c.run("w.out")
            it.execute("destroy srv")  # the server stops with its entity
            with pytest.raises(Exception, match="serves nothing|not running"):
                c.read_vector("v.out")
    finally:
        for e in it.pool.of_kind("ServerCommand"):
            e.on_destroy()


@pytest.mark.slow
def test_the_remote_operator_demo(env, tmp_path):
    """demos/remote.sot on MuJoCo, served; demos/remote_operator.py moves the hand for 3 s and reads it back."""
    proc = _sotshell(str(ROOT / "demos" / "remote.sot"), "--serve", env=env)
    try:
        uri = _wait_uri(proc, timeout=120)
        figures = tmp_path / "operator.json"
        r = subprocess.run([sys.executable, str(ROOT / "demos" / "remote_operator.py"), uri, "--seconds", "3",
                            "--json", str(figures)], capture_output=True, text=True, env=env, timeout=120)
        assert r.returncode == 0, r.stderr
        f = json.loads(figures.read_text())
        assert f["samples"] == 151 and f["fallen"].strip() == "0"
        # the hand follows a target moving at 9 cm/s under a gain of 4: a lag of about 24 mm, not more than 10 cm
        assert 1 < f["error_mean_mm"] < 100, f
        assert "tracking error over the circle" in r.stdout
    finally:
        assert _stop(proc) == 0


def test_random_requests_get_answers_not_failures(client):
    """Random text and names through every operation (the raw IDL calls): answers, SignalError or Refused only."""
    import random

    cs = client._cs
    raw = client._server
    rng = random.Random(12)
    alphabet = "ab .#[](),;\"'\n\t\x00\xff-:>=<019xv.outsetplugnewprocendproctryfor\\€"
    words = ["new", "plug", "set", "proc", "endproc", "->", "for", "try", "v3.out", "v3.set", "coshell.", "help",
             "[3](1,2,3)", "unplug", "signalDep", "sleep", "Pool.list", "coshell.buffer", "1", "=1:2"]
    for i in range(300):
        if i % 2:
            text = "".join(rng.choice(alphabet) for _ in range(rng.randint(0, 40)))
        else:
            text = " ".join(rng.choice(words) for _ in range(rng.randint(1, 6)))
        chars = text.encode("utf-8", "surrogatepass").decode("latin-1") if i % 3 else text.replace("€", "")
        answer = raw.runAndRead(chars)
        assert "internal error" not in answer and "Traceback" not in answer, (text, answer)
        for op in (raw.readVector, raw.createOutputVectorSignal, raw.createInputVectorSignal, raw.complete):
            try:
                op(chars[:30])
            except (cs.SignalError, cs.Refused):
                pass
        try:
            raw.writeOutputVectorSignal(rng.randint(-1, 2), [rng.choice([1.0, float("nan"), 1e308])] * 3)
        except (cs.SignalError, cs.Refused):
            pass
    assert client.run_and_read("v3.out") == "[3](1,2,3)"


@pytest.mark.slow
def test_a_cxx_client_generated_from_the_idl_alone(server, tmp_path):
    """Any language: omniidl's C++ back end and omniORB's C++ library (from the same PyPI package)."""
    import shutil

    from sotshell.remote.orb import prefix

    cxx = shutil.which("g++") or shutil.which("c++")
    if cxx is None:
        pytest.skip("no C++ compiler (apt-get install g++)")
    p = prefix()
    subprocess.run([sys.executable, str(p / "bin" / "omniidl"), "-bcxx", "-C", str(tmp_path),
                    str(ROOT / "idl" / "sot-server.idl")], check=True, timeout=60)
    exe = tmp_path / "client"
    subprocess.run([cxx, "-O0", f"-I{tmp_path}", f"-I{p / 'include'}", str(DATA / "idl_client.cc"),
                    str(tmp_path / "sot-serverSK.cc"), f"-L{p / 'lib'}", "-lomniORB4", "-lomnithread",
                    "-lomniDynamic4", f"-Wl,-rpath,{p / 'lib'}", "-o", str(exe)], check=True, timeout=300)
    r = subprocess.run([str(exe), server["uri"]], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines() == ["runAndRead: [3](1,2,3)", "readVector: 1 2 3",
                                     "SignalError: coshell.cxxOut has size 2; got 3 values"]
