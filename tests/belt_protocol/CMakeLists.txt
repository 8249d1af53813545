# The belt wire protocol, server, client and motor drivers. Network tests use 127.0.0.1 and
# ephemeral ports only.
wayfinder_test(NAME belt_protocol_test
  SOURCES protocol_test.cc driver_auth_test.cc server_test.cc
  LIBS wayfinder::belt_model Threads::Threads
  LABELS belt)
