# The belt wire protocol, server, client and motor drivers. Network tests use 127.0.0.1 and
# ephemeral ports only.
wayfinder_test(NAME belt_protocol_test
  SOURCES protocol_test.cc driver_auth_test.cc server_test.cc handshake_test.cc
  LIBS wayfinder::belt_model Threads::Threads
  LABELS belt)

# The two commands as a user runs them (spawns `wayfinder belt-server --dry-run` on 127.0.0.1:0).
# Signal tests hold a cue with belt_model::NetworkBelt while they signal the server.
wayfinder_test(NAME belt_cli_test
  SOURCES belt_cli_test.cc
  LIBS wayfinder::belt_model Threads::Threads
  LABELS belt)
add_dependencies(belt_cli_test wayfinder)
