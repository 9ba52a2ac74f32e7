// A C++ client of the sotshell server made from idl/sot-server.idl alone (omniidl -bcxx), for tests/test_corba.py.
#include <iostream>
#include "sot-server.hh"

static CorbaServer::CharSeq chars(const char* s) {
  CorbaServer::CharSeq seq;
  size_t n = strlen(s);
  seq.length(n);
  for (size_t i = 0; i < n; ++i) seq[i] = s[i];
  return seq;
}

int main(int argc, char** argv) {
  CORBA::ORB_var orb = CORBA::ORB_init(argc, argv);
  CORBA::Object_var obj = orb->string_to_object(argv[1]);
  CorbaServer::SOT_Server_Command_var sot = CorbaServer::SOT_Server_Command::_narrow(obj);
  sot->run(chars("new VectorConstant cxx"));
  sot->run(chars("cxx.set [3](1,2,3)"));
  CorbaServer::StringStreamer_var os;
  sot->runAndRead(chars("cxx.out"), os);
  std::string text; for (CORBA::ULong i = 0; i < os->length(); ++i) text += (char)os[i];
  std::cout << "runAndRead: " << text << std::endl;
  CorbaServer::DoubleSeq_var v;
  sot->readVector(chars("cxx.out"), v);
  std::cout << "readVector:";
  for (CORBA::ULong i = 0; i < v->length(); ++i) std::cout << " " << v[i];
  std::cout << std::endl;
  CORBA::Long r = sot->createOutputVectorSignal(chars("cxxOut"));
  CorbaServer::DoubleSeq w; w.length(2); w[0] = 4; w[1] = 5;
  sot->writeOutputVectorSignal(r, w);
  try { w.length(3); sot->writeOutputVectorSignal(r, w); }
  catch (CorbaServer::SignalError& e) { std::cout << "SignalError: " << e.reason.in() << std::endl; }
  orb->destroy();
  return 0;
}
