"""A CORBA client made from idl/sot-server.idl alone (omniidl's Python stubs), not through sotshell.remote.

    python idl_client.py STUBS_DIR URI
The stubs are generated beforehand with `omniidl -bpython -C STUBS_DIR idl/sot-server.idl`. omniORBpy from
PyPI (cmeel) needs its libraries loaded globally first; that is the only set-up.
"""

import ctypes
import sys
import sysconfig
from pathlib import Path

lib = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "lib"
for name in ("libomnithread.so", "libomniORB4.so", "libomniDynamic4.so"):
    ctypes.CDLL(str(lib / name), mode=ctypes.RTLD_GLOBAL)
sys.path.insert(0, sys.argv[1])

from omniORB import CORBA  # noqa: E402

import CorbaServer  # noqa: E402

orb = CORBA.ORB_init(["idl_client"], CORBA.ORB_ID)
sot = orb.string_to_object(sys.argv[2])._narrow(CorbaServer.SOT_Server_Command)
print("narrowed:", sot is not None)
for line in ["dyn.createOpPoint lh left_hand", "new FeaturePoint6d featLh", "plug dyn.lh featLh.position",
             "plug dyn.Jlh featLh.Jq", "set featLh.selec 000111", "new FeaturePoint6d featLhDes",
             "featLh.initSdes featLhDes", "new Task taskLh", "taskLh.add featLh", "sot.push taskLh"]:
    sot.run(line)
print("stack:", sot.runAndRead("sot.display").replace("\n", " | "))
print("lh:", list(sot.readVector("dyn.lh")))
print("error:", list(sot.readVector("taskLh.error")))
print("bad:", sot.runAndRead("plug dyn.lh nobody.in").replace("\n", " | "))
rank = sot.createOutputVectorSignal("idlTarget")
sot.writeOutputVectorSignal(rank, [0.1, 0.2, 0.3])
print("target:", list(sot.readVector("coshell.idlTarget")))
try:
    sot.readInputVectorSignal(99)
except CorbaServer.SignalError as e:
    print("signal error:", e.reason)
cid = sot.registerClient(-1)
print("client:", cid)
sot.unregisterClient(cid)
sot.run("sot.rm taskLh")
